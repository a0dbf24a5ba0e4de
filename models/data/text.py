"""Seeded conversational text for the synthetic co-speech corpus: templates × word lists, no external data.

Why: the corpus needs speech with varied rhythm — short and long sentences, questions, exclamations, lists,
numbers, and commas or full stops where a speaker pauses — so that the motion generator sees many prosodic
patterns. A pattern is an opener × a template × a closer (`pattern_count` of them); slots are filled from the
word lists below. Every choice comes from the caller's `numpy.random.Generator`, so a seed fixes the text.
"""

from __future__ import annotations

import re

import numpy as np

WORDS: dict[str, tuple[str, ...]] = {
    "name": (
        "Anna", "Ben", "Carla", "David", "Elena", "Frank", "Grace", "Hiro", "Isabel", "Jamal", "Kate", "Leo",
        "Maya", "Nina", "Omar", "Priya", "Quinn", "Rosa", "Sam", "Tom", "Uma", "Victor", "Wendy", "Yusuf",
    ),
    "place": (
        "the park", "the library", "the station", "the old market", "the beach", "the museum", "the office",
        "the kitchen", "the garden", "the hospital", "the airport", "the cafe", "the mountains", "the city",
        "the lake", "my sister's house", "the bakery", "the gym", "the harbor", "the school",
    ),
    "food": (
        "pizza", "noodles", "fresh bread", "apple pie", "soup", "rice", "pancakes", "tacos", "salad", "cheese",
        "chocolate cake", "curry", "sushi", "strawberries", "coffee", "green tea", "dumplings", "ice cream",
    ),
    "thing": (
        "umbrella", "bicycle", "laptop", "guitar", "notebook", "camera", "backpack", "lamp", "phone", "map",
        "kettle", "jacket", "clock", "ticket", "letter", "plant", "painting", "radio", "key", "blanket",
    ),
    "things": (
        "books", "batteries", "candles", "towels", "oranges", "cups", "pencils", "shoes", "chairs", "plates",
        "flowers", "photos", "tools", "stamps", "socks", "spoons", "maps", "boxes",
    ),
    "activity": (
        "go hiking", "learn the piano", "cook dinner", "clean the garage", "watch a movie", "read a novel",
        "paint the fence", "visit my parents", "plant tomatoes", "fix the sink", "go swimming", "write a letter",
        "take a long walk", "bake some cookies", "play chess", "call an old friend", "try a new recipe",
    ),
    "activity_ing": (
        "hiking", "cooking", "reading", "dancing", "painting", "swimming", "gardening", "running", "singing",
        "talking for hours", "playing cards", "fixing the roof", "watching the rain", "walking the dog",
    ),
    "adjective": (
        "wonderful", "strange", "beautiful", "quiet", "noisy", "amazing", "tiny", "enormous", "bright",
        "cozy", "difficult", "simple", "expensive", "cheap", "fantastic", "boring", "surprising", "lovely",
    ),
    "feeling": (
        "happy", "tired", "excited", "nervous", "surprised", "curious", "relaxed", "confused", "proud",
        "grateful", "worried", "hopeful", "bored", "thrilled",
    ),
    "day": ("Monday", "Tuesday", "Wednesday", "Thursday", "Friday", "Saturday", "Sunday", "the weekend"),
    "period": ("this morning", "last night", "yesterday", "tomorrow", "next week", "last summer", "tonight"),
    "animal": ("cat", "dog", "parrot", "rabbit", "horse", "turtle", "goldfish", "owl", "fox", "hamster"),
    "color": ("red", "blue", "green", "yellow", "purple", "orange", "silver", "black", "white", "pink"),
    "weather": ("sunny", "rainy", "windy", "cloudy", "freezing", "hot", "foggy", "stormy"),
    "topic": (
        "the weather", "music", "football", "the news", "robots", "history", "space travel", "cooking",
        "old movies", "the ocean", "birds", "languages", "mathematics", "gardening", "architecture",
    ),
    "interjection": ("Wow", "Oh no", "Hooray", "Oh my", "Great", "Yes", "Amazing", "Whoa", "Finally", "Oops"),
}  # fmt: skip

# Number slots, with the inclusive range they draw from.
NUMBERS: dict[str, tuple[int, int]] = {
    "count": (2, 12),
    "number": (13, 9999),
    "year": (1950, 2030),
    "hour": (1, 12),
    "percent": (5, 95),
    "price": (2, 500),
    "minutes": (5, 55),
}

# (kind, template). Statements may take a closer; questions and exclamations keep their own ending.
TEMPLATES: tuple[tuple[str, str], ...] = (
    ("statement", "I went to {place} {period}."),
    ("statement", "{name} told me that {place} is {adjective} in the spring."),
    ("statement", "We had {food} for lunch, and it was {adjective}."),
    ("statement", "My {animal} is afraid of the {color} {thing}."),
    ("statement", "I have been {activity_ing} since {year}."),
    ("statement", "It was {weather} all day, so we stayed inside."),
    ("statement", "I really want to {activity} on {day}."),
    ("statement", "{name} and {name} are coming over {period}."),
    ("statement", "The {thing} costs {price} dollars, which is a lot."),
    ("statement", "About {percent} percent of people like {food}."),
    ("statement", "The train leaves at {hour} o'clock."),
    ("statement", "I waited for {minutes} minutes, and nobody came."),
    ("statement", "There are {count} {things} on the table."),
    ("statement", "I found a {color} {thing} near {place}."),
    ("statement", "We talked about {topic} for a long time."),
    ("statement", "I feel {feeling} today."),
    ("statement", "That was the most {adjective} {thing} I have ever seen."),
    ("statement", "First we {activity}, then we eat {food}, and then we rest."),
    ("statement", "I was going to {activity}, but then {name} called."),
    ("statement", "{name} says the {thing} is broken again."),
    ("statement", "The weather {period} was {weather} and {weather}."),
    ("statement", "I think {topic} is {adjective}."),
    ("statement", "My grandmother grew up near {place} in {year}."),
    ("statement", "The room number is {number}."),
    ("statement", "It takes {minutes} minutes to walk to {place}."),
    ("statement", "I am not sure. Maybe {day}. Maybe later."),
    ("statement", "Slowly, carefully, {name} opened the {thing}."),
    ("statement", "When I was young, I loved {activity_ing}."),
    ("statement", "{name} bought {count} {things} and a {color} {thing}."),
    ("statement", "The {animal} sat by the window, watching the rain."),
    ("statement", "To be fair, the {food} at {place} is {adjective}."),
    ("statement", "No. Not today. I am too {feeling}."),
    ("statement", "It is {adjective}, it is {adjective}, and it is mine."),
    ("statement", "We need to leave by {hour}, or we will miss it."),
    ("statement", "The answer is {number}, give or take a few."),
    ("statement", "I read somewhere that {animal}s can live for {count} years."),
    ("question", "Have you ever been to {place}?"),
    ("question", "What do you think about {topic}?"),
    ("question", "Do you want {food} or {food}?"),
    ("question", "Can you help me {activity} on {day}?"),
    ("question", "Where did you put the {thing}?"),
    ("question", "Is it {weather} outside right now?"),
    ("question", "Why is {name} so {feeling} today?"),
    ("question", "How many {things} do we need?"),
    ("question", "Did you really pay {price} dollars for that?"),
    ("question", "Would you rather {activity} or {activity}?"),
    ("question", "Who told you about {place}?"),
    ("question", "Wait, what time is it? Is it already {hour}?"),
    ("question", "Have you seen my {color} {thing} anywhere?"),
    ("question", "So, what happened next?"),
    ("question", "Are you coming with us {period}?"),
    ("question", "What was the best thing about {year}?"),
    ("exclamation", "{interjection}! That is {adjective}!"),
    ("exclamation", "I can't believe it!"),
    ("exclamation", "{interjection}, look at that {animal}!"),
    ("exclamation", "I could eat {food} every day!"),
    ("exclamation", "We did it! We finally did it!"),
    ("exclamation", "Stop! Don't touch the {thing}!"),
    ("exclamation", "{name}, you are {adjective}!"),
    ("exclamation", "What a {adjective} day!"),
    ("exclamation", "{interjection}! {count} in a row!"),
    ("exclamation", "Come on, {name}, hurry up!"),
    ("list", "We need {things}, {things}, and {things}."),
    ("list", "On the list: {food}, {food}, {food}, and {food}."),
    ("list", "{name}, {name}, and {name} all agreed."),
    ("list", "Red, green, blue, and {color}: pick one."),
    ("list", "One, two, three, and go!"),
    ("list", "I like {activity_ing}, {activity_ing}, and {activity_ing}."),
    ("list", "Monday, Wednesday, and {day} work for me."),
    ("list", "Bring the {thing}, the {thing}, and the {thing}."),
    ("short", "Yes."),
    ("short", "Okay, sure."),
    ("short", "Really?"),
    ("short", "Not bad."),
    ("short", "Thank you so much."),
    ("short", "Hmm, let me think."),
    ("short", "Absolutely."),
    ("short", "Of course!"),
    ("short", "I see."),
    ("short", "Good morning, {name}."),
)

OPENERS: tuple[str, ...] = (
    "", "Well, ", "So, ", "You know, ", "Honestly, ", "Okay. ", "Hmm. ", "Oh! ", "Actually, ", "Listen, ",
    "By the way, ", "Anyway, ",
)  # fmt: skip

CLOSERS: tuple[str, ...] = ("", ", right?", ", I think.", ", to be honest.", ". Anyway.", ", you know?")

_SLOT = re.compile(r"\{(\w+)\}")
_PROPER = frozenset((*WORDS["name"], *WORDS["day"], "I"))


def _patterns_of(kind: str) -> int:
    closers = len(CLOSERS) if kind == "statement" else 1
    openers = 1 if kind == "short" else len(OPENERS)
    return openers * closers


def _lower_first(text: str) -> str:
    """Lower-case the first word after an opener unless it is a name, a day or "I"."""
    first = re.split(r"[\s,!?.']", text, maxsplit=1)[0]
    return text if first in _PROPER else text[0].lower() + text[1:]


def pattern_count() -> int:
    """Distinct sentence patterns (opener × template × closer) the generator can produce."""
    return sum(_patterns_of(kind) for kind, _ in TEMPLATES)


def _fill(template: str, rng: np.random.Generator) -> str:
    """Fill the slots; a word list slot used twice in one sentence gets two different words."""
    used: set[str] = set()

    def slot(match: re.Match[str]) -> str:
        name = match.group(1)
        if name in NUMBERS:
            low, high = NUMBERS[name]
            return str(int(rng.integers(low, high + 1)))
        options = [word for word in WORDS[name] if word not in used]
        word = options[int(rng.integers(len(options)))]
        used.add(word)
        return word

    return _SLOT.sub(slot, template)


def sentence(rng: np.random.Generator) -> str:
    """One sentence: a template with its slots filled, maybe with an opener and (statements) a closer."""
    kind, template = TEMPLATES[int(rng.integers(len(TEMPLATES)))]
    text = _fill(template, rng)
    if kind != "short" and rng.random() < 0.4:
        opener = OPENERS[int(rng.integers(1, len(OPENERS)))]
        text = opener + (text if opener.endswith((". ", "! ")) else _lower_first(text))
    if kind == "statement" and rng.random() < 0.3:
        text = text[:-1] + CLOSERS[int(rng.integers(1, len(CLOSERS)))]
    return text


def passage(rng: np.random.Generator, min_words: int) -> list[str]:
    """Sentences until they hold at least `min_words` words (at least one sentence)."""
    sentences: list[str] = []
    words = 0
    while not sentences or words < min_words:
        sentences.append(sentence(rng))
        words += len(sentences[-1].split())
    return sentences
