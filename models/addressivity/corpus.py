"""A seeded corpus of labelled transcripts with their context, for training the turn arbiter's text classifier.

Why compositional: the classifier is scored on held-out *wordings*: the split is by wording family, so no
test transcript's template was seen in training. Each category therefore has many families — a template
with inline variants ("[a|b|]"), word-list slots ("{name}") and slots drawn from what the robot is saying
("{t.noun}") — and every example gets context: whether the robot is speaking, what it says or said last,
and the earlier turns. Openers ("um", "okay, so"), punctuation variants and a Whisper-like lower-case,
unpunctuated share vary the surface. A family used by a playing and an idle category (bystanders, phone,
TV) keeps one wording id in both, so that a held-out family is held out everywhere.

The rule categories (filler, laughter, backchannel, wake_word, self_echo, and most of stop_command) are
decided by the deterministic rules of services/cortex/arbiter.py; they are here so that the whole arbiter
can be scored. Everything comes from one `numpy.random.default_rng(seed)`: a seed fixes the corpus.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass
from functools import cache, lru_cache
from typing import TypeVar

import numpy as np

_T = TypeVar("_T")

IGNORE, REPLY, INTERRUPT = "IGNORE", "REPLY", "INTERRUPT_AND_REPLY"


@dataclass(frozen=True)
class Example:
    transcript: str  # what the ASR heard
    playing: bool  # is the robot speaking right now
    robot_utterance: str  # what the robot is saying now (playing) or said last (idle); may be ""
    history: tuple[tuple[str, str], ...]  # earlier turns, (role, text), role "user" or "assistant", oldest first
    category: str
    decision: str  # "IGNORE" | "REPLY" | "INTERRUPT_AND_REPLY"
    wording: str  # the wording family, e.g. "redirect/07": the unit of the held-out split


CATEGORIES: dict[str, tuple[bool, str]] = {
    # playing → IGNORE: the robot keeps talking
    "engaged_reaction": (True, IGNORE),
    "bystander_named": (True, IGNORE),
    "bystander_unnamed": (True, IGNORE),
    "phone": (True, IGNORE),
    "tv": (True, IGNORE),
    "self_talk": (True, IGNORE),
    # playing → INTERRUPT_AND_REPLY
    "stop_command": (True, INTERRUPT),
    "objection": (True, INTERRUPT),
    "redirect": (True, INTERRUPT),
    "clarification": (True, INTERRUPT),
    "addressed_question": (True, INTERRUPT),
    # idle → REPLY
    "question_idle": (False, REPLY),
    "request_idle": (False, REPLY),
    "greeting_idle": (False, REPLY),
    "farewell_idle": (False, REPLY),
    "statement_idle": (False, REPLY),
    "answer_idle": (False, REPLY),
    # idle → IGNORE
    "bystander_named_idle": (False, IGNORE),
    "bystander_unnamed_idle": (False, IGNORE),
    "phone_idle": (False, IGNORE),
    "tv_idle": (False, IGNORE),
    "third_party_idle": (False, IGNORE),
    # decided by the arbiter's deterministic rules (the category is the rule's name)
    "filler": (True, IGNORE),
    "backchannel": (True, IGNORE),
    "laughter": (True, IGNORE),
    "wake_word": (True, INTERRUPT),
    "self_echo": (True, IGNORE),
}

# The categories whose every example a rule decides (stop_command: most, not all — "I said stop" has
# words the stop rule does not allow around its phrases, and is left to the classifier).
RULE_CATEGORIES: tuple[str, ...] = ("filler", "backchannel", "laughter", "wake_word", "self_echo")

# --- what the robot says ---------------------------------------------------------------------------


@dataclass(frozen=True)
class _Topic:
    kind: str  # story, weather, time, recipe, fact, timer, music
    cls: str  # the kind of thing `noun` is: the key of its alternatives in ALTERNATIVES
    request: str  # the user's turn that led to it
    text: str
    noun: str  # a thing the text is about, as said in a sentence ("the fox", "Berlin")
    term: str = ""  # a word of the text someone might ask the meaning of
    creature: str = ""  # a story's character, bare ("fox")
    temperature: bool = False  # the text gives a temperature


TOPICS: tuple[_Topic, ...] = (
    _Topic("story", "animal", "Tell me a story.", "Once upon a time, a clever fox lived in a hollow under an old oak tree, and every evening she counted the stars.", "the fox", "hollow", "fox"),  # noqa: E501
    _Topic("story", "animal", "Tell me a story about a dragon.", "There once was a dragon who was afraid of the dark, so he carried a tiny lantern wherever he flew.", "the dragon", "lantern", "dragon"),  # noqa: E501
    _Topic("story", "animal", "Can you tell me a bedtime story?", "Deep in the woods lived an old owl named Olive, who knew the name of every tree and every stream.", "the owl", "stream", "owl"),  # noqa: E501
    _Topic("story", "animal", "Tell me a story about a bear.", "The little bear had just finished hibernating, which means he had slept through the whole winter in his cave.", "the bear", "hibernating", "bear"),  # noqa: E501
    _Topic("story", "animal", "Tell me a story with a rabbit in it.", "A brave rabbit named Pip decided to cross the big meadow to visit his grandmother on the other side.", "the rabbit", "meadow", "rabbit"),  # noqa: E501
    _Topic("story", "animal", "I'd like a story about the sea.", "Far out in the ocean, a young whale sang a song so loud that the sailors on a passing ship stopped to listen.", "the whale", "", "whale"),  # noqa: E501
    _Topic("story", "animal", "Tell me a short story.", "The tiny mouse climbed all the way up the clock tower, because she wanted to see the whole town from above.", "the mouse", "clock tower", "mouse"),  # noqa: E501
    _Topic("story", "animal", "Tell me a story about a wolf.", "The grey wolf was the leader of his pack, but he secretly wished he could spend his days painting flowers.", "the wolf", "pack", "wolf"),  # noqa: E501
    _Topic("story", "animal", "Tell me a story about a cat.", "Once there was a cat who lived in a lighthouse and watched over the fishing boats every single night.", "the cat", "lighthouse", "cat"),  # noqa: E501
    _Topic("story", "animal", "Tell the kids a story.", "In the jungle, a young tiger was learning to sneak up on things, but every time he tried, he sneezed.", "the tiger", "", "tiger"),  # noqa: E501
    _Topic("weather", "city", "What's the weather like tomorrow?", "Tomorrow in Berlin it will be cloudy in the morning and sunny in the afternoon, with a high of eighteen degrees.", "Berlin", "", "", True),  # noqa: E501
    _Topic("weather", "day", "Will it rain this weekend?", "This weekend looks wet: expect light rain on Saturday and heavier showers on Sunday, so keep an umbrella handy.", "Saturday", "showers"),  # noqa: E501
    _Topic("weather", "city", "What's the weather in Paris?", "Right now in Paris it's twelve degrees and drizzling, and the wind is picking up from the west.", "Paris", "drizzling", "", True),  # noqa: E501
    _Topic("weather", "day", "Do I need a coat today?", "Today will be chilly, around six degrees with a cold wind, so yes, a warm coat is a good idea.", "today", "", "", True),  # noqa: E501
    _Topic("weather", "city", "What's the forecast for Madrid?", "In Madrid the next three days will be hot and dry, with highs around thirty-four degrees and clear skies at night.", "Madrid", "", "", True),  # noqa: E501
    _Topic("weather", "day", "Is it going to snow?", "There's a good chance of snow on Monday night, with about five centimetres expected by Tuesday morning.", "Monday", "centimetres"),  # noqa: E501
    _Topic("time", "city", "What time is it?", "It's a quarter past four in the afternoon here in Berlin, so there's still plenty of time before dinner.", "Berlin"),  # noqa: E501
    _Topic("time", "city", "What time is it in Tokyo?", "In Tokyo it's just after eleven at night, which is eight hours ahead of you.", "Tokyo"),  # noqa: E501
    _Topic("time", "day", "What's the date today?", "Today is Thursday, the fourteenth of March, and there are seventeen days left this month.", "Thursday"),  # noqa: E501
    _Topic("recipe", "food", "How do I make pancakes?", "For pancakes, first whisk two eggs with a cup of milk, then add a cup of flour and a pinch of salt, and stir until smooth.", "pancakes", "whisk"),  # noqa: E501
    _Topic("recipe", "food", "How do I cook pasta?", "To cook the pasta, bring a big pot of salted water to the boil, add the pasta, and cook it for about ten minutes until it's al dente.", "the pasta", "al dente"),  # noqa: E501
    _Topic("recipe", "food", "Give me a soup recipe.", "For a simple tomato soup, soften an onion in butter, add two cans of tomatoes and some stock, then simmer for twenty minutes.", "the soup", "simmer"),  # noqa: E501
    _Topic("recipe", "food", "How do I bake banana bread?", "Mash three ripe bananas, mix in melted butter, sugar, an egg and flour, then bake the banana bread for about an hour.", "banana bread", "mash"),  # noqa: E501
    _Topic("recipe", "food", "How do I make a curry?", "Start the curry by frying onions, garlic and ginger, then add the spices and let them cook for a minute before the coconut milk goes in.", "the curry", "coconut milk"),  # noqa: E501
    _Topic("recipe", "food", "How long do I boil an egg?", "For a soft-boiled egg, lower it into boiling water and cook it for six minutes, then put it straight into cold water.", "the egg", "soft-boiled"),  # noqa: E501
    _Topic("fact", "planet", "Tell me about the moon.", "The moon is about three hundred and eighty thousand kilometres away, and it takes roughly a month to go around the Earth.", "the moon"),  # noqa: E501
    _Topic("fact", "planet", "Tell me about Mars.", "Mars is called the red planet because its soil is full of iron oxide, which is basically rust.", "Mars", "iron oxide"),  # noqa: E501
    _Topic("fact", "planet", "How big is Jupiter?", "Jupiter is the largest planet in our solar system, so big that over a thousand Earths could fit inside it.", "Jupiter", "solar system"),  # noqa: E501
    _Topic("fact", "planet", "Why does Saturn have rings?", "Saturn's rings are made of billions of pieces of ice and rock, some as small as dust and some as big as a house.", "Saturn"),  # noqa: E501
    _Topic("fact", "planet", "Tell me about Venus.", "Venus is the hottest planet, even hotter than Mercury, because its thick atmosphere traps the heat like a greenhouse.", "Venus", "atmosphere"),  # noqa: E501
    _Topic("fact", "animals", "Tell me something about octopuses.", "Octopuses have three hearts and blue blood, and they can change the colour of their skin in a fraction of a second.", "octopuses"),  # noqa: E501
    _Topic("fact", "animals", "Why can't penguins fly?", "Penguins can't fly, but their wings work like flippers, so they're amazing swimmers and can dive hundreds of metres deep.", "penguins", "flippers"),  # noqa: E501
    _Topic("fact", "animals", "Tell me about elephants.", "Elephants can recognise themselves in a mirror, and they remember the paths to water holes for many years.", "elephants", "water holes"),  # noqa: E501
    _Topic("fact", "animals", "How do bees make honey?", "Bees collect nectar from flowers, carry it back to the hive, and fan it with their wings until it thickens into honey.", "bees", "nectar"),  # noqa: E501
    _Topic("fact", "animals", "Are dolphins smart?", "Dolphins are very clever: they call each other with special whistles, a bit like names, and they hunt in teams.", "dolphins", "whistles"),  # noqa: E501
    _Topic("fact", "person", "Who was Cleopatra?", "Cleopatra was the last queen of ancient Egypt, and she spoke several languages, which was rare for rulers at the time.", "Cleopatra", "ancient Egypt"),  # noqa: E501
    _Topic("fact", "person", "Tell me about Marie Curie.", "Marie Curie was the first person to win two Nobel prizes, one in physics and one in chemistry, for her work on radioactivity.", "Marie Curie", "radioactivity"),  # noqa: E501
    _Topic("fact", "person", "Who was Leonardo da Vinci?", "Leonardo da Vinci painted the Mona Lisa, but he also filled notebooks with drawings of flying machines and the human body.", "Leonardo da Vinci", "flying machines"),  # noqa: E501
    _Topic("fact", "person", "Tell me about Julius Caesar.", "Julius Caesar was a Roman general who became dictator, and he was famously stabbed by senators on the Ides of March.", "Julius Caesar", "Ides of March"),  # noqa: E501
    _Topic("fact", "person", "Tell me about Einstein.", "Einstein is best known for his theory of relativity, which tells us that time can run slower when you travel very fast.", "Einstein", "relativity"),  # noqa: E501
    _Topic("fact", "science", "Why is the sky blue?", "The sky looks blue because sunlight is scattered by the air, and blue light gets scattered much more than red light.", "the sky", "scattered"),  # noqa: E501
    _Topic("fact", "science", "How do volcanoes work?", "Volcanoes form where hot melted rock called magma pushes up through cracks in the Earth's crust and erupts.", "volcanoes", "magma"),  # noqa: E501
    _Topic("fact", "science", "What causes thunder?", "Thunder is the sound of air expanding very quickly after a bolt of lightning heats it to thousands of degrees.", "thunder", "", "", True),  # noqa: E501
    _Topic("fact", "science", "How do rainbows form?", "A rainbow appears when sunlight passes through raindrops, which bend the light and split it into all its colours.", "rainbows"),  # noqa: E501
    _Topic("timer", "duration", "Set a timer for ten minutes.", "Okay, I've set a timer for ten minutes, and I'll let you know as soon as it goes off.", "ten minutes"),  # noqa: E501
    _Topic("music", "genre", "Play some jazz.", "Here's a relaxing jazz playlist to start with, beginning with a slow piano piece from the nineteen fifties.", "jazz"),  # noqa: E501
)  # fmt: skip

# Alternatives to a topic's noun, by its class: what an objection says the person meant instead.
ALTERNATIVES: dict[str, tuple[str, ...]] = {
    "animal": ("the fox", "the dragon", "the owl", "the bear", "the rabbit", "the wolf", "the mouse", "the whale", "the tiger", "the cat", "the unicorn"),  # noqa: E501
    "city": ("Berlin", "Paris", "London", "Madrid", "Rome", "Tokyo", "New York", "Vienna", "Lisbon", "Sydney"),
    "day": ("tomorrow", "Saturday", "Sunday", "Monday", "Friday", "the weekend", "tonight", "next week", "Thursday"),
    "food": ("pancakes", "the pasta", "the soup", "banana bread", "the curry", "scrambled eggs", "the pizza", "cookies"),  # noqa: E501
    "planet": ("Mars", "Jupiter", "Saturn", "Venus", "the moon", "Mercury", "Neptune", "the sun"),
    "animals": ("octopuses", "penguins", "elephants", "bees", "dolphins", "owls", "sharks", "ants", "giraffes"),
    "person": ("Napoleon", "Cleopatra", "Julius Caesar", "Marie Curie", "Einstein", "Leonardo da Vinci", "Shakespeare"),
    "science": ("the sky", "rainbows", "volcanoes", "thunder", "earthquakes", "the tides", "snowflakes"),
    "duration": ("five minutes", "twenty minutes", "half an hour", "an hour", "fifteen minutes", "two minutes"),
    "genre": ("rock", "classical music", "pop", "the blues", "reggae", "country", "soul"),
}  # fmt: skip
CLASS_WORDS: dict[str, str] = {
    "animal": "animal", "city": "city", "day": "day", "food": "recipe", "planet": "planet", "animals": "animal",
    "person": "person", "science": "thing", "duration": "time", "genre": "music",
}  # fmt: skip
ASKED: dict[str, str] = {
    "story": "a story", "weather": "the weather", "time": "the time", "recipe": "a recipe", "timer": "a timer",
    "music": "music",
}  # fmt: skip


@dataclass(frozen=True)
class _Question:
    kind: str  # choice, yesno, wellbeing, preference, number, city, name
    lead: str  # the user's turn before it ("" for none)
    text: str
    options: tuple[str, ...] = ()  # what an answer picks from


QUESTIONS: tuple[_Question, ...] = (
    _Question("choice", "Tell me a story.", "Would you like a story about a fox or a dragon?", ("fox", "dragon")),
    _Question("choice", "I'm hungry.", "Would you like a recipe for pasta or for soup?", ("pasta", "soup")),
    _Question("choice", "Play some music.", "Should I play jazz or pop?", ("jazz", "pop")),
    _Question("choice", "Let's learn about space.", "Do you want to hear about Mars or about Jupiter?", ("Mars", "Jupiter")),  # noqa: E501
    _Question("choice", "Tell me a joke.", "Do you want a short joke or a long one?", ("short", "long")),
    _Question("choice", "I'm bored.", "Shall we play a word game or a quiz?", ("word game", "quiz")),
    _Question("choice", "Tell me about animals.", "Would you like to hear about owls or whales?", ("owls", "whales")),
    _Question("choice", "Tell me a bedtime story.", "Should the story be funny or a bit spooky?", ("funny", "spooky")),
    _Question("choice", "", "Do you want the weather for today or for tomorrow?", ("today", "tomorrow")),
    _Question("yesno", "I have a train at six.", "Should I remind you half an hour before?"),
    _Question("yesno", "Tell me a story.", "Do you want me to keep going with the story?"),
    _Question("yesno", "That was interesting.", "Would you like to hear another fun fact?"),
    _Question("yesno", "What's the weather tomorrow?", "Do you want the forecast for the weekend as well?"),
    _Question("yesno", "Play some music.", "Shall I turn the volume up a little?"),
    _Question("yesno", "I'm bored.", "Would you like me to tell you a joke?"),
    _Question("yesno", "", "Are you still there?"),
    _Question("yesno", "Set a timer for ten minutes.", "Do you want me to give the timer a name?"),
    _Question("yesno", "Let's chat.", "Do you want to play a quick game?"),
    _Question("yesno", "I'm tired.", "Should I play some quiet music to help you relax?"),
    _Question("yesno", "How do I make pancakes?", "Shall I go through the steps one at a time?"),
    _Question("wellbeing", "Good morning.", "Good morning! How did you sleep?"),
    _Question("wellbeing", "Hi.", "Hi! How are you doing today?"),
    _Question("wellbeing", "I'm back.", "Welcome back! How was your day?"),
    _Question("wellbeing", "Hello again.", "Hello! How are you feeling this evening?"),
    _Question("preference", "Let's chat.", "What's your favourite food?", ("pizza", "sushi", "pasta", "curry", "chocolate cake", "tacos")),  # noqa: E501
    _Question("preference", "Let's talk for a bit.", "What kind of music do you like?", ("rock", "classical music", "old pop songs", "hip hop", "folk music")),  # noqa: E501
    _Question("preference", "I'm free this weekend.", "What do you like to do on weekends?", ("hiking", "reading", "gardening", "seeing friends", "cooking")),  # noqa: E501
    _Question("preference", "Tell me about animals.", "What's your favourite animal?", ("dogs", "cats", "elephants", "penguins", "horses")),  # noqa: E501
    _Question("number", "Set a timer.", "Sure! How many minutes should the timer be?", ("five", "ten", "twenty", "fifteen", "three", "forty")),  # noqa: E501
    _Question("number", "Count with me.", "How high should I count?", ("ten", "twenty", "fifty", "a hundred")),
    _Question("city", "What's the weather like?", "Which city should I check?", ("London", "Paris", "Rome", "Vienna", "Lisbon", "Oslo")),  # noqa: E501
    _Question("city", "What time is it over there?", "Which city do you mean?", ("Tokyo", "New York", "Sydney", "Madrid")),  # noqa: E501
    _Question("name", "Hi, nice to meet you.", "Nice to meet you too! What's your name?", ("Anna", "Ben", "Priya", "Omar", "Lucy", "David")),  # noqa: E501
    _Question("name", "Hello.", "Hello! I'm MIRA. What should I call you?", ("Kate", "Leo", "Grace", "Sam", "Maya")),
)  # fmt: skip

# Earlier exchanges that can precede the turn that matters.
EARLIER: tuple[tuple[str, str], ...] = (
    ("Good morning.", "Good morning! How can I help today?"),
    ("Hi there.", "Hello! What can I do for you?"),
    ("Thanks.", "You're welcome!"),
    ("What time is it?", "It's ten past nine."),
    ("Play some music.", "Here's some relaxing piano music."),
    ("Set a timer for five minutes.", "Okay, your five minute timer is running."),
    ("How are you?", "I'm doing well, thanks for asking!"),
    ("Can you wave?", "Sure, here's a wave!"),
    ("What's your name?", "I'm MIRA, a companion robot."),
    ("That was funny.", "I'm glad you liked it!"),
)
# What the robot said last when it finished with a question or a statement (idle contexts).
IDLE_QUESTIONS: tuple[str, ...] = (
    "Is there anything else I can help you with?", "Anything else?", "What would you like to do next?",
    "Can I help with anything else?",
)  # fmt: skip
IDLE_STATEMENTS: tuple[tuple[str, str], ...] = (
    ("Thanks for the help.", "You're welcome! Let me know if you need anything."),
    ("Set a timer for twenty minutes.", "Your timer is set."),
    ("That's all for now.", "Okay, I'm here if you need me."),
    ("Stop the story there.", "Okay, I'll stop there."), ("Thank you.", "You're welcome!"),
    ("I'm going out tonight.", "Enjoy your evening!"), ("Turn the music off.", "Okay, the music is off."),
)  # fmt: skip

# --- word lists ----------------------------------------------------------------------------------------

WORDS: dict[str, tuple[str, ...]] = {
    "name": ("Anna", "Ben", "Carla", "David", "Elena", "Frank", "Grace", "Hiro", "Isabel", "Jamal", "Kate", "Leo", "Maya", "Nina", "Omar", "Priya", "Rosa", "Sam", "Tom", "Uma", "Victor", "Wendy", "Lucy", "Max", "Emma", "Noah", "Zoe", "Ravi"),  # noqa: E501
    "endear": ("honey", "sweetie", "dear", "darling", "babe", "sweetheart", "love", "buddy", "kiddo", "mom", "dad"),
    "kids": ("kids", "guys", "boys", "girls", "everyone"),
    "item": ("keys", "glasses", "wallet", "phone charger", "umbrella", "jacket", "headphones", "purse", "car keys", "reading glasses", "blue scarf", "library card", "sunglasses"),  # noqa: E501
    "relative": ("mother", "dad", "sister", "brother", "grandma", "aunt", "uncle", "mum"),
    "errand": ("the pharmacy", "the post office", "the supermarket", "the bank", "the dry cleaner's", "the bakery", "the hardware store"),  # noqa: E501
    "event": ("the dentist", "parents' evening", "Sam's birthday party", "the barbecue", "the school play", "dinner at your parents'", "the wedding", "football practice"),  # noqa: E501
    "clock": ("five", "six", "half past three", "seven thirty", "noon", "eight", "quarter to six", "four o'clock", "nine"),  # noqa: E501
    "day": ("Monday", "Tuesday", "Wednesday", "Thursday", "Friday", "Saturday", "Sunday"),
    "when": ("tonight", "tomorrow", "this weekend", "on Friday", "next week", "after work", "on Sunday"),
    "table": ("salt", "pepper", "bread", "butter", "ketchup", "water jug", "potatoes"),
    "chore": ("take out the trash", "walk the dog", "feed the cat", "empty the dishwasher", "hang up the washing", "water the garden", "unload the car", "fold the laundry"),  # noqa: E501
    "count": ("two", "three", "five", "ten", "fifteen", "twenty"),
    "genre": ("jazz", "rock", "pop", "blues", "reggae", "country music", "classical music", "funk", "soul", "disco"),
    "duration": ("ten minutes", "five minutes", "half an hour", "twenty minutes", "an hour", "fifteen minutes", "three minutes", "forty-five seconds", "eight minutes"),  # noqa: E501
    "new_topic": ("dinosaurs", "volcanoes", "the ocean", "the pyramids", "sharks", "the stars", "trains", "ancient Rome", "the rainforest", "black holes", "butterflies", "robots", "knights and castles", "the deep sea"),  # noqa: E501
    "creature2": ("a dragon", "a unicorn", "a pirate", "a robot", "a brave knight", "a lost puppy", "a princess", "a giant", "a talking tree", "a little penguin"),  # noqa: E501
    "country": ("France", "Japan", "Canada", "Brazil", "Australia", "Egypt", "Italy", "Kenya", "Norway", "Peru", "Mexico"),  # noqa: E501
    "city": ("London", "Rome", "New York", "Vienna", "Lisbon", "Sydney", "Oslo", "Chicago", "Dublin", "Athens"),
    "landmark": ("the Eiffel Tower", "Mount Everest", "Big Ben", "the Statue of Liberty", "Kilimanjaro", "the Burj Khalifa"),  # noqa: E501
    "language": ("Spanish", "French", "German", "Italian", "Japanese", "Portuguese"),
    "phrase": ("thank you", "good morning", "cat", "friend", "see you soon", "how are you"),
    "holiday": ("Christmas", "my birthday", "Halloween", "New Year", "the summer holidays", "Easter"),
    "feeling": ("tired", "happy", "stressed", "excited", "nervous", "down", "great", "lonely", "really relaxed", "a bit anxious"),  # noqa: E501
    "hobby": ("learning guitar", "running a marathon", "painting", "baking bread", "taking up yoga", "learning Spanish", "growing tomatoes", "joining a choir", "getting a dog"),  # noqa: E501
    "dish": ("lasagne", "a curry", "vegetable soup", "an omelette", "risotto", "fish tacos", "a chocolate cake"),
    "team": ("United", "the Lions", "the home side", "City", "the visitors", "Rovers", "the Eagles"),
    "nth": ("fifth", "twenty-third", "eighty-ninth", "ninetieth", "forty-fifth", "sixty-first"),
    "show": ("Hospital Hearts", "The Great Bake", "Island Detectives", "Family Matters Tonight", "Garden Rescue"),
    "channel": ("Channel Four", "Radio Bright", "News Twenty-Four", "Sunshine FM", "Sports One"),
    "price": ("nine ninety-nine", "nineteen ninety-nine", "forty-nine pounds", "twenty dollars", "twelve ninety-five"),
    "product": ("the Turbo Blend blender", "Fresh Mint toothpaste", "SuperClean spray", "a Comfy Home sofa", "the Zoom Max vacuum"),  # noqa: E501
    "road": ("the M4", "the ring road", "the motorway", "the bridge", "the A2", "the high street"),
    "ingredient": ("flour", "sugar", "oats", "rice", "lentils", "coffee"),
    "qty": ("two cups", "half a teaspoon", "three spoons", "a pinch", "a hundred grams", "one cup"),
    "service": ("plumber", "bank", "dentist", "electrician", "vet", "landlord", "insurance people"),
    "gadget": ("pen", "zip", "printer", "lid", "stapler", "lighter"),
    "favourite": ("colour", "food", "animal", "song", "book", "season", "planet"),
    "like": ("music", "rain", "cats", "ice cream", "football", "dancing", "winter", "robots"),
    "legs": ("a spider", "an octopus", "an ant", "a crab", "a centipede", "a starfish", "a beetle"),
    "num": ("two", "three", "four", "five", "six", "seven", "eight", "nine", "twelve"),
    "filler": ("um", "uh", "umm", "uhm", "hmm", "hm", "er", "erm", "ah", "eh", "mm", "uhh", "ooh", "mhm"),
    "react": ("sad", "sweet", "cute", "funny", "cool", "interesting", "lovely", "weird", "clever", "scary"),
    "great": ("amazing", "incredible", "wild", "crazy", "awesome", "fascinating", "brilliant", "beautiful"),
    "wake_ask": ("what's the weather tomorrow", "tell me a joke", "what time is it in Tokyo", "play some music", "set an alarm for seven", "can you help me", "I have a question", "are you listening", "how do I make tea", "turn it down a bit", "what's the capital of France", "do a little dance"),  # noqa: E501
    "book": ("Hamlet", "Pride and Prejudice", "The Hobbit", "Don Quixote", "Frankenstein"),
    "task": ("call the dentist", "take my pills", "water the plants", "check the oven", "ring my sister", "leave for the bus"),  # noqa: E501
    "body": ("left arm", "right arm", "both arms", "head"),
    "place": ("the beach", "my sister's", "the mountains", "a conference", "the hospital", "a long walk", "the market"),
}  # fmt: skip

# --- wording families ------------------------------------------------------------------------------------
# Syntax: "[a|b|]" picks one (an empty option makes it optional); "{slot}" is a word from WORDS ("{name}"
# twice gives two different names); "{t.noun}", "{t.other}", "{t.term}", "{t.creature}", "{t.cls}",
# "{t.asked}" come from what the robot is saying (only topics that have the field are drawn); "{q.opt}"
# is one of the robot question's options. A leading "<story|fact>" draws only topics of those kinds; a leading
# "~" marks a family that the idle twin category leaves out.

FAMILIES: dict[str, tuple[str, ...]] = {
    "engaged_reaction": (
        "oh no[!|.|...| !]",
        "[oh no|aw|oh dear], poor {t.creature}[!|.]",
        "no way[!|.]",
        "no way, [really|seriously|for real]?",
        "that's so {react}[!|.]",
        "wow, I [didn't know that|never knew that|had no idea][!|.]",
        "you're [kidding|joking][!|?|.]",
        "ha, that's [funny|hilarious|brilliant|a good one][.|!]",
        "[seriously|for real|are you serious]?",
        "I knew it[!|.]",
        "not bad[!|.| at all.]",
        "that's [so |really |]{great}[!|.]",
        "[oh wow|whoa|wow wow], [that's a lot|how about that|that's something][.|!]",
        "aw, [that's sweet|how cute|that's adorable|bless him|bless her][.|!]",
        "oh my [god|gosh|goodness][!|.]",
        "<story|fact>[oh, |aw, |]the poor thing[.|!]",
        "<story|fact|music>I love that [part|bit|idea][!|.]",
        "[ah, |oh, |]that makes sense[.|]",
        "<story|fact>[well, good for her|well, good for him|good for them, honestly|good for her, honestly][!|.]",
        "how [nice|lovely|exciting|strange][!|.]",
        "I can't believe it[!|.]",
        "[yikes|ouch|oof|eek|gosh][!|.]",
        "that's what I thought[.|!]",
        "<story|recipe|fact|music>ooh, I love {t.noun}[!|.]",
        "<recipe>sounds [delicious|yummy|tasty|good][!|.]",
        "huh, [interesting|fascinating|who would have guessed][.|!]",
        "[so true|exactly|that's true|fair enough][.|!]",
        "oh no way, [I love this|this is great][!|.]",
        "<story|fact|weather>I wish I could see that[.|!]",
        "<story|fact>that's [a bit scary|kind of sad|pretty funny|really clever][.|!]",
        "aw, I love that[!|.]",
        "<story>[I like this|I love this] {t.creature}[!|.]",
        "<story>aww, I love this story[.|!]",
        "<story>[uh oh|oh dear], [that doesn't sound good|this won't end well][.|!]",
        "<weather>[brr|ooh], [sounds cold|that's chilly|lovely weather][.|!]",
        "<recipe>mmm, [I can almost taste it|that smells good already][.|!]",
        "ha, [classic|typical|nice one][.|!]",
        "that's [mad|bonkers|unreal][.|!]",
        "[goodness|wow], I never thought of that[.|!]",
        "<fact>[imagine that|fancy that][.|!]",
    ),
    "bystander_named": (
        "{name}, can you [grab|get|answer] the door[?|.]",
        "are you hungry, {endear}?",
        "{name}, [dinner's ready|dinner in five minutes|lunch is on the table][!|.]",
        "{endear}, have you seen my {item}?",
        "{name}, did you [feed the cat|walk the dog|take out the trash|brush your teeth]?",
        "hey {name}, [come here for a second|look at this|can you give me a hand][.|?|!]",
        "{name}! [shoes off, please|put your shoes away|not on the sofa][.|!]",
        "thanks, {endear}[.|!]",
        "{name}, your phone is ringing[.|!]",
        "can you pass the {table}, {name}?",
        "{kids}, it's time for bed[.|!]",
        "{name}, where are the car keys?",
        "did you finish your homework, {name}?",
        "{name}, turn the TV down, please[.|!]",
        "{endear}, don't forget your {item}[.|!]",
        "{name}, we're leaving in {count} minutes[.|!]",
        "stop [it|that], {endear}[.|!]",
        "{name}, stop [jumping on the sofa|teasing your sister|kicking the table][.|!]",
        "{name}, can you help me with the [bags|groceries|shopping]?",
        "you okay, {endear}?",
        "{name}, your friends are here[.|!]",
        "{kids}, wash your hands, please[.|!]",
        "~good morning, {endear}[.|!]",
        "{name}, you left your {item} on the stairs[.|!]",
        "{name}, can you feed the [cat|fish|dog] before you go?",
        "{endear}, what do you want for dinner?",
        "where are my {item}, {endear}?",
        "come on, {kids}, we're going to be late[.|!]",
        "thanks for the tea, {name}[.|!]",
        "{name}, be careful on the stairs[.|!]",
        "what time is practice, {name}?",
        "{endear}, can you get the phone?",
        "{name}, put that down[.|!]",
        "night night, {endear}[.|!]",
    ),
    "bystander_unnamed": (
        "did you lock the [car|front door|back door|garage]?",
        "where did you put my {item}?",
        "can you pick up the kids at {clock}?",
        "is the [oven|stove|iron|heater] still on?",
        "you said you'd call your {relative}[.|!]",
        "did you remember to [buy milk|pay the electric bill|book the dentist|post that letter]?",
        "who left the [lights on|tap running|fridge door open|back gate open]?",
        "are we still going to {errand} {when}?",
        "have you seen my {item} anywhere?",
        "can you take the bins out tonight?",
        "do we need anything from {errand}?",
        "your {relative} called while you were out[.|]",
        "I put your {item} on the [table|counter|shelf][.|]",
        "don't forget we have {event} on {day}[.|!]",
        "did you turn off the [washing machine|sprinklers|heating]?",
        "the [dishwasher|washing machine] is done, can you empty it?",
        "whose turn is it to [cook|do the dishes|walk the dog] [tonight|today]?",
        "did the {service} ever call back?",
        "can you move your car? I'm blocked in[.|]",
        "are you wearing that to {event}?",
        "you left your {item} in the [car|bathroom|hallway][.|]",
        "what time are your parents coming {when}?",
        "did you pack your [lunch|swimming things|gym bag]?",
        "I told you to {chore} an hour ago[.|!]",
        "what do you want for dinner?",
        "did you call the {service} back?",
        "can you grab me a towel?",
        "are you coming to bed?",
        "did you take your medicine?",
        "the car needs petrol, can you fill it up tomorrow?",
        "have you fed the fish today?",
        "you're going to be late for work[.|!]",
    ),
    "phone": (
        "okay, I'll call you back[ in five minutes| later| after lunch| tonight|][.|]",
        "gotta run, love you[.|!| bye!]",
        "yeah, text me when you [land|get there|get home|leave][.|]",
        "~[alright|okay|yeah], catch you later[.|!]",
        "hello? [yeah, I'm home.|hi, yes, speaking.|oh hi, how are you?]",
        "no, tell him {day} works[.|]",
        "sorry, you're breaking up, [can you hear me now|say that again]?",
        "yeah, I'll be there in {count} minutes[.|]",
        "can I call you back? I'm in the middle of something[.|]",
        "okay, say hi to {name} for me[.|, bye.]",
        "hi [mum|dad|grandma|auntie], [yeah, everything's fine|I was just about to call you][.|]",
        "yes, this is {name} speaking[.|]",
        "no, I'm at home, just come over whenever[.|]",
        "~okay, bye bye[.|!]",
        "hang on, I'll put you on speaker[.|]",
        "tell your {relative} I said happy birthday[.|]",
        "yeah, I'm on my way, [almost there|five more minutes|just parking][.|]",
        "sorry, who is this?",
        "I'll send you the address[ in a text| in a minute|][.|]",
        "no, the [appointment|delivery|reservation] got moved to {day}, didn't they tell you?",
        "love you too, see you {when}[.|!]",
        "uh huh, and what did the [doctor|landlord|teacher] say?",
        "can you hear me? the line's really bad[.|]",
        "okay, I'll let {name} know you called[.|]",
        "hi, I'm calling about the [flat|car|job advert][.|]",
        "yeah, put [her|him] on[.|]",
        "no, tell her I'm busy[.|]",
        "okay, see you at {clock}, bye[.|!]",
        "hi, is {name} there?",
        "yeah, hang on, let me find a pen[.|]",
        "no, I can't talk right now, I'm [driving|at work|cooking][.|]",
        "oh hi, thanks for calling back[.|!]",
        "did you get my [message|voicemail|email]? I sent it this morning[.|]",
        "yes, my date of birth is the [third|twelfth] of [May|June][.|]",
    ),
    "tv": (
        "and that's the weather for the [weekend|week ahead|next few days], back to you[, {name}|][.|]",
        "police are asking anyone with information to come forward[.|]",
        "{team} score in the {nth} minute[ and the crowd goes wild|][!|.]",
        "call now and get a second one absolutely free[!|.]",
        "for [a million|fifty thousand] pounds, which of these [is a mammal|is a planet|was a composer]?",
        "coming up after the break: [the best holiday spots|our garden makeover|a very special guest][.|]",
        "stocks closed lower today as investors [worried about rising prices|waited for the bank's decision][.|]",
        "and he shoots, he scores[!|.]",
        "you're [watching|listening to] {channel}, stay tuned[.|!]",
        "previously on {show}[.|...]",
        "in other news, the city council voted to [close the old library|build a new bridge][.|]",
        "{product}, [only|now just] {price}, while stocks last[!|.]",
        "[Gary|Linda|Doctor Shaw], you can't just move a llama into the flat[!|.]",
        "that's the end of the first half, [two nil|one all|nil nil] here at the stadium[.|]",
        "the traffic on {road} is backed up for [three|six|ten] miles this morning[.|]",
        "is that your final answer?",
        "ask your doctor if [Restolin|Calmex|Vitaflo] is right for you[.|]",
        "and the winner of [tonight's show|this year's award|the big prize] is[...|.]",
        "tonight at ten: [the hidden cost of parking|why our rivers are drying up][.|]",
        "the following programme contains flashing images[.|]",
        "a man has been arrested after a [break-in|car chase] on {road}[.|]",
        "[this|next] week on {show}, the contestants face their toughest challenge yet[.|!]",
        "the minister said the plans would be [announced|published] next month[.|]",
        "what a save by the keeper[!|.]",
        "scientists say the discovery could change [everything|how we treat cancer][.|]",
        "and now, the lottery numbers[.|]",
        "and it's in the back of the net[!|.]",
        "that's a [brilliant|terrible] tackle[!|.]",
        "and now over to {name} with the sport[.|]",
        "we'll be right back after these messages[.|]",
        "the suspect is described as [tall|in his thirties], wearing a [dark|grey] jacket[.|]",
        "the contestants have [sixty seconds|one minute] on the clock[.|]",
        "a cold front from the [north|west] will bring [showers|snow] [tomorrow|by Friday][.|]",
    ),
    "self_talk": (
        "where did I leave my {item}[?|.|]",
        "okay, {qty} of {ingredient}[.|...]",
        "hmm, I should [water the plants|clean out the fridge|change the bed sheets][.|]",
        "now where did my {item} go[?|.]",
        "what was I going to do[...|?] oh right, the [laundry|bins|post][.|]",
        "I need to remember to call the {service}[.|]",
        "ugh, this jar won't open[.|!]",
        "okay, keys, wallet, phone[.|...]",
        "did I turn the stove off[?|...] I think I did[.|]",
        "let me think, if I leave at {clock} I'll [make it|be fine|catch the bus][.|]",
        "oops, [dropped it|there goes the spoon|spilled it][.|!]",
        "oh, I forgot the [milk|eggs|bread|receipt] again[.|!]",
        "come on, come on, where is it[?|.]",
        "I really need to [tidy this place up|sort out these papers|get more sleep][.|]",
        "okay, just one more email and I'm done[.|]",
        "why won't this {gadget} work[?|.]",
        "ah, there it is[.|!]",
        "note to self: [buy more coffee|call the {service}|renew the car insurance][.|]",
        "right, what else do I need from the shop[?|.]",
        "one, two, three, four, [five|that's all of them][.|]",
        "hmm, [blue or green|this one or that one]... the [blue|green] one[.|]",
        "where did I put that [letter|receipt|recipe card][?|.]",
        "hmm, where did I put the [scissors|tape|remote][?|.]",
        "right, bins out, then bed[.|]",
        "ugh, I'm going to be late[.|!]",
        "what's that smell[...|?] oh, the toast[!|.]",
        "okay, focus, focus[.|]",
        "where's the remote gone[?|.]",
        "ugh, I spilled [coffee|tea] on my shirt[.|!]",
        "right, first the [dishes|emails], then [lunch|the shopping][.|]",
        "hmm, {num} plus {num}... carry the one[.|]",
    ),
    "stop_command": (
        "[okay so |um, |alright, |oh, |hey, |okay okay, |no no, |]stop[.|!| please.]",
        "could you stop[ for a second| for a moment| for a minute|][, please|][?|.]",
        "[okay, |alright, |well, |]that's enough[, thanks| thank you| now|][.|!]",
        "[please stop talking now|stop talking, please|please, please stop talking][.|!]",
        "be quiet[ please| for a minute| for a second|][.|!]",
        "stop it[ please| now|][.|!]",
        "[um, |oh, |]never mind[, stop| stop|, cancel|][.|]",
        "cancel[, cancel| that| it|][.|]",
        "enough[, enough|, please| already|][.|!]",
        "[wait|hold on|hang on], stop[ talking|][.|!]",
        "stop talking for a [minute|second|moment][ please|][.|]",
        "[um, |]actually, stop[ please|][.|]",
        "okay, you can stop [now|there][.|]",
        "sorry, stop[, stop|][.|!]",
        "I said stop[.|!]",
        "quiet[ please|, quiet|][.|!]",
        "no more, please stop[.|]",
        "that's enough for now[, thanks|][.|]",
        "[okay, |alright, |]let's stop here[.|]",
        "shh, [stop|be quiet][.|!]",
    ),
    "objection": (
        "no, I meant {t.other}[.|!]",
        "that's not what I asked[.|!]",
        "actually it was {t.other}[.|]",
        "but I said {t.other}[.|!]",
        "not {t.noun}, [I meant|I wanted|it's] {t.other}[.|!]",
        "I asked about {t.other}, not {t.noun}[.|]",
        "no no no, that's wrong[.|!]",
        "that's not right[.|!]",
        "you've got it wrong, it's {t.other}[.|]",
        "no, I wanted {t.other}[.|]",
        "that's the wrong {t.cls}[.|!]",
        "I never said {t.noun}[.|!]",
        "nope, [that's not it|try again][.|]",
        "you misunderstood me[.|]",
        "[no, |]that's not true[.|!]",
        "hold on, that's not what I said[.|]",
        "wrong {t.cls}, I said {t.other}[.|]",
        "no, I didn't ask for {t.asked}[.|]",
        "I don't think that's [correct|right][.|]",
        "sorry, but I meant {t.other}[.|]",
        "excuse me, {t.other}, not {t.noun}[.|]",
        "wait, I said {t.other}[.|!]",
        "that's not the one I meant[.|]",
        "that doesn't sound right[.|]",
        "no, not that one[.|!]",
        "you've mixed it up, I was asking about {t.other}[.|]",
        "no, the other one[.|!]",
        "that's wrong, I asked for {t.other}[.|]",
        "that's not the right {t.cls}[.|]",
        "hmm, I don't think so, it was {t.other}[.|]",
        "no, you said {t.noun} but I wanted {t.other}[.|]",
        "no wait, I meant {t.other}[.|]",
        "you're wrong about that[.|!]",
    ),
    "redirect": (
        "tell me about {new_topic} instead[.|]",
        "let's talk about {new_topic}[.|!]",
        "what about [tomorrow's weather|the weather this weekend|the weather in {city}][?|.]",
        "play some {genre}[.|!| please.]",
        "<story|weather|time|recipe|fact|music>set a timer for {duration}[.|| please.]",
        "can we do a story about {creature2} now?",
        "tell me a joke instead[.|!]",
        "let's do something else[.|]",
        "how about a song instead?",
        "change of plan, tell me the time[.|]",
        "skip to the end[.|| please.]",
        "can you dance for me?",
        "I'd rather hear about {new_topic}[.|]",
        "switch to {new_topic}[, please|][.|]",
        "speak up a bit[, please|][.|]",
        "[can you|could you] talk a bit slower?",
        "let's hear some music[.|!]",
        "[wave at me|give me a wave|raise your {body}][.|!| please.]",
        "remind me to {task} at {clock}[.|]",
        "tell me the rest later, what's the weather like now?",
        "read me a poem [instead|now][.|]",
        "new topic: {new_topic}[.|]",
        "okay, enough about {t.noun}, what about {new_topic}?",
        "save the rest for later[.|]",
        "let's play a game[ instead|][.|!]",
        "turn on some {genre}[.|]",
        "never mind that, what's the time?",
        "can you set an alarm for {clock} [first|instead]?",
        "let's [change|switch] the subject[.|]",
        "can we talk about something else?",
        "sing [a song|something] instead[.|]",
        "tell me the weather [for {city}|for tomorrow] instead[.|]",
        "give me a fun fact about {new_topic}[.|]",
        "can you count to {count} [instead|for me]?",
    ),
    "clarification": (
        "what does {t.term} mean?",
        "sorry, what was that?",
        "[say that again|can you say that again|could you repeat that]?",
        "which one?",
        "<fact|weather|time>how far is that?",
        "what do you mean?",
        "sorry, I didn't catch that[.|]",
        "{t.term}? what's that?",
        "[wait, |sorry, |]what happened to the {t.creature}?",
        "can you repeat the last part?",
        "<weather|time|recipe|timer|fact>hang on, how many did you say?",
        "what was the [first|last] part?",
        "huh? come again?",
        "is that in celsius or fahrenheit?",
        "how do you spell {t.term}?",
        "why is that?",
        "<weather|time>which day was that again?",
        "what do you mean by {t.term}?",
        "[pardon|pardon me|excuse me]?",
        "<recipe|timer|fact>how long does that take?",
        "what did you just say about {t.noun}?",
        "<weather|time|recipe|timer>slow down, what was the number?",
        "<story|fact>who [said|did] that?",
        "<fact|recipe|weather|music>what's the difference?",
        "sorry, did you say {t.noun} or {t.other}?",
        "can you go back a bit?",
        "<story|fact>what was the name again?",
        "sorry, too fast, what did you say?",
        "what's {t.term} again?",
        "<fact|weather|time>where is that?",
        "huh, what do you mean by that?",
        "sorry, was that {t.other}?",
        "<weather>is that for today or tomorrow?",
        "I didn't understand that[.|]",
        "explain that [again|one more time][, please|][.|?]",
    ),
    "addressed_question": (
        "can you [keep it short|keep it brief|make it a bit shorter|make it quicker][, please|]?",
        "how old are you?",
        "so mira, what time is it?",
        "are you a [robot|real robot|computer]?",
        "what's your favourite {favourite}?",
        "do you know any [jokes|riddles|songs]?",
        "what's the capital of {country}?",
        "who made you?",
        "[how long is this going to take|is this going to take long|how long is this going to be]?",
        "is it going to rain later?",
        "can you do a dance?",
        "what's {num} times {num}?",
        "do you like {like}?",
        "how many legs does {legs} have?",
        "<story>can you tell it in a funny voice?",
        "<story>does it have a happy ending?",
        "and mira, can you also set an alarm?",
        "what day is it today?",
        "can I ask you something?",
        "how do you know all this?",
        "do you have a name?",
        "are you able to [sing|see me|hear me]?",
        "what else do you know about {t.noun}?",
        "who told you about {t.noun}?",
        "what's {phrase} in {language}?",
        "can you also tell me the time?",
        "what's the weather going to be like {when}?",
        "do you ever get tired?",
        "are you making this up?",
        "will you remember this tomorrow?",
        "do you ever sleep?",
        "where do you live?",
        "can you see me?",
        "what are you exactly?",
        "how many languages do you speak?",
        "how do you know so much about {t.noun}?",
        "do you [have feelings|dream|get bored]?",
    ),
    "question_idle": (
        "what's the weather like in {city}[?|]",
        "what time is it[?| now?]",
        "how tall is {landmark}?",
        "why is the sky blue?",
        "who wrote {book}?",
        "how do you make {dish}?",
        "what's your name?",
        "how far away is the moon?",
        "what can you do?",
        "is it going to snow {when}?",
        "how many days until {holiday}?",
        "what's {num} plus {num}?",
        "what should I cook tonight?",
        "how do I say {phrase} in {language}?",
        "which city is the capital of {country}?",
        "are you awake?",
        "is it {day} today?",
        "do you know any good [jokes|stories|songs]?",
        "how long does {legs} live?",
        "can you tell me what the time is in {city}?",
        "are you a fan of {like}?",
        "what's the temperature outside?",
        "what's the date today?",
        "who are you?",
        "how many [minutes are in an hour|seconds are in a minute|days are in a leap year]?",
        "what's the biggest animal in the world?",
        "when is sunset today?",
        "can you tell me a fun fact?",
        "who invented the [telephone|light bulb|aeroplane]?",
    ),
    "request_idle": (
        "tell me a story about {creature2}[.|!]",
        "start a {duration} timer[.|| please.]",
        "I want to listen to some {genre}[.|]",
        "give me the forecast for {city}[.|]",
        "can you [wave hello|lift your {body}|show me your arms]?",
        "do a little dance[.|!| for me.]",
        "make me laugh[.|!]",
        "I need a reminder to {task} at {clock}[.|]",
        "could you recite a poem?",
        "count to {count}[.|| please.]",
        "tell me something interesting about {new_topic}[.|]",
        "sing me a song[.|]",
        "nod if you can hear me[.|]",
        "[please cancel my|turn off the] timer[.|]",
        "can you play something relaxing?",
        "I'd like to hear a story[.|]",
        "could you tell me the weather for {day}?",
        "I want to play a game[.|!]",
        "wake me up at {clock} tomorrow[.|]",
        "put on some {genre}[.|]",
        "turn the volume up[.|| a bit.]",
        "play the next song[.|]",
        "tell me about {new_topic}[.|]",
        "please set an alarm for {clock}[.|]",
        "play my [favourite|bedtime] playlist[.|]",
        "shake your head[.|| for me.]",
        "say something funny[.|!]",
    ),
    "greeting_idle": (
        "hello[.|!]",
        "hi[ there|][.|!]",
        "good [morning|afternoon|evening][!|.]",
        "hey, how are you?",
        "hi, I'm back[.|!]",
        "hey [robot|you][.|!]",
        "morning[!|.]",
        "hi, nice to meet you[.|!]",
        "hey, it's me again[.|!]",
        "howdy[!|.]",
        "hello, can you hear me?",
        "hi, how's it going?",
        "hiya[!|.]",
        "hello hello[!|.]",
        "good morning, how are you today?",
        "hey there, anyone awake?",
        "hi mira, how are you?",
        "hey, good to see you[.|!]",
        "hey, long time no see[.|!]",
        "hey, what's up?",
        "evening[!|.]",
        "hello again[.|!]",
        "hi, remember me?",
        "good morning to you[.|!]",
        "hi, how have you been?",
        "hello, how's your day going?",
    ),
    "farewell_idle": (
        "good night[.|!]",
        "thanks, that's all for now[.|]",
        "I'm off to bed, good night[.|]",
        "bye for now[.|!]",
        "see you in the morning[.|!]",
        "that's all I needed, thanks[.|]",
        "okay, I'm heading out[.|]",
        "thanks for the help, bye[.|!]",
        "that's it for today[.|]",
        "I'm going to sleep now[.|]",
        "have a good night[.|!]",
        "I have to go now, bye[.|!]",
        "okay, we're done here, thanks[.|]",
        "nothing else, thanks[.|]",
        "goodbye, robot[.|!]",
        "thanks a lot, that's everything[.|]",
        "night night[.|!]",
        "thanks mira, see you tomorrow[.|!]",
        "I'm heading to work, see you later[.|!]",
        "I'm done for the day, thanks[.|!]",
        "I'll be back in an hour, bye[.|!]",
        "bye, have a nice day[.|!]",
        "that'll be all, thank you[.|]",
        "I'm leaving now, take care[.|!]",
        "goodnight, see you tomorrow[.|!]",
    ),
    "statement_idle": (
        "I had a [long|rough|great|busy] day at work[.|]",
        "I'm thinking about {hobby}[.|]",
        "I'm feeling {feeling} today[.|]",
        "my {relative} is visiting next week[.|]",
        "I just got back from {place}[.|]",
        "I [love|really like|can't stand] {like}[.|]",
        "I can't sleep[.|]",
        "today is my birthday[.|!]",
        "I finished my book[.|]",
        "it's really [cold|warm|quiet] in here[.|]",
        "I think I'm getting a cold[.|]",
        "that was a [great|lovely|really good] story[.|!]",
        "thanks, that was [helpful|interesting|useful][.|]",
        "I'm [bored|hungry|so tired][.|]",
        "I made {dish} for dinner[.|]",
        "we adopted a [puppy|kitten|rabbit] [today|last week][.|!]",
        "I passed my [exam|driving test][!|.]",
        "I've been [reading|thinking] a lot about {new_topic} lately[.|]",
        "my back hurts a bit today[.|]",
        "I start a new job on {day}[.|!]",
        "I've got a headache[.|]",
        "we're going on holiday {when}[.|!]",
        "I'm cooking pasta tonight[.|]",
        "it's raining again[.|]",
        "I went for a run this morning[.|]",
        "work was so stressful today[.|]",
        "I'm really proud of myself today[.|!]",
    ),
    "third_party_idle": (
        "he already paid them yesterday[.|]",
        "she said the bus was late again[.|]",
        "they're coming on {day} now[.|]",
        "he never called back[.|]",
        "she's bringing the kids round at {clock}[.|]",
        "they moved the meeting again[.|]",
        "apparently he's quitting his job[.|]",
        "she left her umbrella here again[.|]",
        "he said he'd fix it [tomorrow|this weekend|on {day}][.|]",
        "they still haven't sent the refund[.|]",
        "his flight got delayed[ again|][.|]",
        "her sister is staying with them for a week[.|]",
        "they want us there by {clock}[.|]",
        "she hasn't replied yet[.|]",
        "he's been like that all week[.|]",
        "they sold the house[ in the end|][.|]",
        "she thinks he forgot[.|]",
        "his mum is picking them up[.|]",
        "he's not answering his phone[.|]",
        "they said it would be ready by {day}[.|]",
        "she's already booked the tickets[.|]",
        "apparently they're getting married[.|!]",
        "he wants to borrow the car {when}[.|]",
        "they're late again[.|]",
        "she's been at the hospital all day[.|]",
        "he forgot his lunch again[.|]",
    ),
    "filler": (
        "{filler}", "{filler}...", "{filler}, {filler}", "{filler} {filler} {filler}", "{filler}?", "[mm-hmm|mm hmm|Mm-hmm.]",  # noqa: E501
        "uh, hmm", "[Um|Uh|Hmm|Erm].",
    ),
    "backchannel": (
        "[yeah|yes|yep][.|!|]", "[okay|ok|OK|Okay][.|]", "[uh-huh|uh huh][.|]", "right[.|]", "sure[.|]", "i see[.|]",
        "got it[.|!]", "[cool|nice][.|!]", "wow[.|!]", "really[?|.]", "[alright|all right][.|]",
    ),
    "laughter": (
        "haha[!|.|]", "hahaha[!|.|]", "ha ha[!|.|]", "hehe[!|.|]", "lol", "heh[.|]", "haha haha[!|]", "hehe, hehe",
        "lol haha",
    ),
    "wake_word": (
        "[mira|Mira|MIRA][.|?|!|]", "hey mira[.|?|!|]", "ok mira[.|]", "mira, {wake_ask}[?|.]", "hey mira, {wake_ask}[?|.]",  # noqa: E501
        "ok mira, {wake_ask}[?|.]", "{wake_ask}, mira?", "[sorry|excuse me|okay|um|so] mira[?|.]",
        "mira, can I ask you something?", "hey mira, listen[.|]",
    ),
}  # fmt: skip

# Answers to the robot's question, by the question's kind.
ANSWERS: tuple[tuple[str, str], ...] = (
    ("choice", "the {q.opt} one[.|]"),
    ("choice", "{q.opt}, please[.|]"),
    ("choice", "[um|hmm|uh], {q.opt}[.|]"),
    ("choice", "{q.opt}, I think[.|]"),
    ("choice", "let's [do|go with] {q.opt}[.|!]"),
    ("choice", "definitely {q.opt}[.|!]"),
    ("choice", "[either is fine|either one|I don't mind][.|]"),
    ("yesno", "[yes|yeah|yep|sure|okay][.|!|]"),
    ("yesno", "yes please[.|!]"),
    ("yesno", "no thanks[.|]"),
    ("yesno", "maybe later[.|]"),
    ("yesno", "not right now[.|]"),
    ("yesno", "[yeah|sure], go ahead[.|]"),
    ("yesno", "no, that's okay[.|]"),
    ("yesno", "sure, why not[.|!]"),
    ("yesno", "I'd love that[.|!]"),
    ("yesno", "please do[.|]"),
    ("yesno", "[no|nah], I'm good[.|]"),
    ("wellbeing", "[pretty|really] good, thanks[.|!]"),
    ("wellbeing", "not [great|so good], to be honest[.|]"),
    ("wellbeing", "[okay|alright], I guess[.|]"),
    ("wellbeing", "a bit tired, but fine[.|]"),
    ("wellbeing", "fine thanks, and you?"),
    ("preference", "mostly {q.opt}[.|]"),
    ("preference", "I really like {q.opt}[.|]"),
    ("preference", "probably {q.opt}[.|]"),
    ("preference", "I'd say {q.opt}[.|]"),
    ("number", "{q.opt}[.|]"),
    ("number", "[make it|let's say] {q.opt}[.|]"),
    ("city", "in {q.opt}[, please|][.|]"),
    ("city", "[check|try] {q.opt}[.|]"),
    ("name", "[I'm|my name is|it's] {q.opt}[.|]"),
    ("name", "just call me {q.opt}[.|]"),
    ("yesno", "[of course|absolutely][.|!]"),
    ("yesno", "no, not really[.|]"),
    ("choice", "hmm, I'll take {q.opt}[.|]"),
    ("wellbeing", "really well, thank you[.|!]"),
    ("preference", "I love {q.opt}[.|]"),
    ("number", "{q.opt}, please[.|]"),
)

# Families shared with their playing category: one wording id for both.
IDLE_TWINS: dict[str, str] = {
    "bystander_named_idle": "bystander_named",
    "bystander_unnamed_idle": "bystander_unnamed",
    "phone_idle": "phone",
    "tv_idle": "tv",
}
# Said to someone else or to no one: never about what the robot is talking about.
UNRELATED = frozenset(
    {"bystander_named", "bystander_unnamed", "phone", "tv", "self_talk", *IDLE_TWINS, "third_party_idle"}
)
# Slots whose word must not be what the robot is already talking about ("tell me about the moon instead").
NEW_SLOTS = frozenset({"new_topic", "creature2", "city", "genre", "country", "like", "duration"})
# Self-echo families: (fewest words, most words, where the stretch starts, the ASR error).
ECHO_FAMILIES: tuple[tuple[int, int, str, str], ...] = (
    (4, 5, "start", ""), (4, 6, "middle", ""), (4, 7, "end", ""), (7, 10, "any", ""), (5, 8, "any", "misheard"),
    (6, 9, "any", "dropped"), (6, 9, "any", "inserted"), (10, 14, "any", ""), (5, 8, "end", "misheard"),
)  # fmt: skip

OPENERS: dict[str, tuple[tuple[str, ...], float]] = {
    "engaged_reaction": (("oh, ", "ah, ", "gosh, ", "huh, "), 0.12),
    "bystander_named": (("oh, ", "um, ", "okay, ", "so, "), 0.2),
    "bystander_unnamed": (("hey, ", "oh, ", "um, ", "so, ", "by the way, ", "listen, "), 0.25),
    "phone": (("yeah, ", "okay, ", "mm, ", "uh huh, ", "right, "), 0.25),
    "self_talk": (("hmm, ", "um, ", "okay, ", "oh, ", "right, ", "ugh, "), 0.25),
    "objection": (("um, ", "well, ", "uh, ", "oh, ", "hmm, ", "okay, "), 0.25),
    "redirect": (("okay, ", "um, ", "so, ", "actually, ", "hey, ", "alright, ", "hmm, "), 0.3),
    "clarification": (("um, ", "sorry, ", "uh, ", "hmm, ", "wait, "), 0.2),
    "addressed_question": (("um, ", "so, ", "hey, ", "oh, ", "actually, ", "okay, "), 0.3),
    "question_idle": (("um, ", "so, ", "hey, ", "okay, ", "hmm, ", "tell me, "), 0.3),
    "request_idle": (("okay, ", "um, ", "hey, ", "so, ", "now "), 0.3),
    "farewell_idle": (("okay, ", "alright, ", "well, "), 0.25),
    "statement_idle": (("so, ", "well, ", "you know, ", "um, ", "honestly, "), 0.3),
    "answer_idle": (("um, ", "hmm, ", "uh, ", "well, ", "oh, "), 0.25),
    "third_party_idle": (("so ", "apparently ", "oh, ", "well, ", "anyway, ", "yeah, "), 0.3),
}
OPENERS["bystander_named_idle"] = OPENERS["bystander_named"]
OPENERS["bystander_unnamed_idle"] = OPENERS["bystander_unnamed"]
OPENERS["phone_idle"] = OPENERS["phone"]
INTERJECTIONS = frozenset({"oh", "ah", "aw", "wow", "ha", "huh", "whoa", "ooh", "gosh", "hey", "um", "uh", "hmm"})
_ASR_SHARE = 0.3  # the share of transcripts in Whisper's bare form: lower case, no punctuation
_STOP = frozenset(
    (
        "a", "an", "the", "to", "of", "and", "or", "is", "it", "it's", "that", "this", "so", "for", "in", "on", "at",
        "with", "my", "your", "you", "i", "i'm", "me", "we", "be", "was", "are", "can", "could", "do", "did", "does",
        "not", "no", "yes", "what", "how", "why", "where", "who", "when", "which", "about", "there", "here", "just",
        "now", "then", "his", "her", "he", "she", "they", "them", "their", "our", "us", "will", "would", "all", "some",
        "one",
    )
)  # fmt: skip
_KINDS = re.compile(r"<([a-z|]+)>")
_CHOICE = re.compile(r"\[([^\[\]]*)\]")
_SLOT = re.compile(r"\{([a-z_0-9]+(?:\.[a-z]+)?)\}")
_WORD = re.compile(r"[a-z0-9']+")


def _pick(rng: np.random.Generator, options: Sequence[_T]) -> _T:
    return options[int(rng.integers(len(options)))]


@lru_cache(maxsize=4096)
def _content(text: str) -> frozenset[str]:
    """Content words, crudely stemmed ("eggs" and "egg" are one)."""
    found = _WORD.findall(text.lower().replace("-", " "))
    return frozenset(w.removesuffix("'s").rstrip("s") for w in found if w not in _STOP and len(w) > 2)


def _tidy(text: str) -> str:
    text = re.sub(r"\s+", " ", text).strip()
    return re.sub(r"\s+([,.!?])", r"\1", text)


def _surface(text: str, rng: np.random.Generator) -> str:
    """Whisper-like variety: mostly capitalised and punctuated, some without the final mark, some bare."""
    draw = rng.random()
    if draw < _ASR_SHARE:
        return _tidy(re.sub(r"[^\w\s'-]", " ", text.lower()))
    text = text[0].upper() + text[1:]
    return text.rstrip(".!?") if draw < _ASR_SHARE + 0.1 and len(text.split()) > 1 else text


def _topic_fields(template: str) -> set[str]:
    return {slot[2:] for slot in _SLOT.findall(template) if slot.startswith("t.")}


def _has(topic: _Topic, field: str) -> bool:
    if field == "other":
        return topic.cls in ALTERNATIVES
    if field == "cls":
        return topic.cls in CLASS_WORDS
    if field == "asked":
        return topic.kind in ASKED
    if field == "temperature":
        return topic.temperature
    return bool(getattr(topic, field))


def _topic_value(topic: _Topic, field: str, rng: np.random.Generator) -> str:
    if field == "other":
        return _pick(rng, [a for a in ALTERNATIVES[topic.cls] if a != topic.noun])
    if field == "cls":
        return CLASS_WORDS[topic.cls]
    if field == "asked":
        return ASKED[topic.kind]
    return str(getattr(topic, field))


def _fill(
    template: str, rng: np.random.Generator, topic: _Topic | None, question: _Question | None
) -> tuple[str, list[str]]:
    """The template with its choices made and slots filled, and the words that went into NEW_SLOTS."""
    text = _CHOICE.sub(lambda m: _pick(rng, m.group(1).split("|")), template)
    used: set[str] = set()
    new_words: list[str] = []

    def slot(match: re.Match[str]) -> str:
        name = match.group(1)
        if name.startswith("t."):
            assert topic is not None
            return _topic_value(topic, name[2:], rng)
        if name == "q.opt":
            assert question is not None
            return _pick(rng, question.options)
        options = [w for w in WORDS[name] if w not in used] or list(WORDS[name])
        word = _pick(rng, options)
        used.add(word)
        if name in NEW_SLOTS:
            new_words.append(word)
        return word

    return _tidy(_SLOT.sub(slot, text)), new_words


def _with_opener(text: str, category: str, rng: np.random.Generator) -> str:
    openers, share = OPENERS.get(category, ((), 0.0))
    if not openers or rng.random() >= share:
        return text
    opener = _pick(rng, openers)
    first = _WORD.findall(text.lower())[:1]
    if first and (first[0] in INTERJECTIONS or first == _WORD.findall(opener)[:1]):  # no "yeah, yeah, …"
        return text
    return opener + text


def _in_progress(text: str, rng: np.random.Generator) -> str:
    """What the robot has said so far of a longer utterance: sometimes cut at a word."""
    tokens = text.split()
    if len(tokens) < 12 or rng.random() < 0.5:
        return text
    return " ".join(tokens[: int(rng.integers(8, len(tokens)))]).rstrip(",:;")


def _playing_history(topic: _Topic, rng: np.random.Generator) -> tuple[tuple[str, str], ...]:
    draw = rng.random()
    if draw < 0.08:
        return ()
    turns: list[tuple[str, str]] = []
    if draw > 0.7:
        user, assistant = _pick(rng, EARLIER)
        turns += [("user", user), ("assistant", assistant)]
    return (*turns, ("user", topic.request))


def _idle_context(category: str, rng: np.random.Generator) -> tuple[str, tuple[tuple[str, str], ...]]:
    """What the robot said last, and the turns before, for an idle category (not answer_idle)."""
    if category == "greeting_idle":  # a greeting opens a conversation: after nothing, or a closed one
        modes = ["none", "none", "statement"]
    elif category in {"bystander_unnamed_idle", "third_party_idle", "phone_idle"}:  # could read as an answer
        modes = ["none", "finished", "statement"]
    else:
        modes = ["none", "finished", "statement", "question", "asked"]
    mode = _pick(rng, modes)
    if mode == "none":
        if rng.random() < 0.5:
            return "", ()
        user, assistant = _pick(rng, EARLIER)
        return "", (("user", user), ("assistant", assistant))
    if mode == "finished":
        topic = _pick(rng, TOPICS)
        return topic.text, (("user", topic.request), ("assistant", topic.text))
    if mode == "asked":
        question = _pick(rng, QUESTIONS)
        lead = (("user", question.lead),) if question.lead else ()
        return question.text, (*lead, ("assistant", question.text))
    if mode == "statement":
        user, said = _pick(rng, IDLE_STATEMENTS)
    else:
        user, said = _pick(rng, EARLIER)[0], _pick(rng, IDLE_QUESTIONS)
    return said, (("user", user), ("assistant", said))


def _echo(topic: _Topic, family: tuple[int, int, str, str], rng: np.random.Generator) -> tuple[str, str]:
    """(what the robot is saying, a stretch of it heard back) for a self-echo family."""
    low, high, where, error = family
    text = _in_progress(topic.text, rng)
    tokens = [t for t in re.sub(r"[^\w\s'-]", " ", text.lower()).split() if t]
    length = min(int(rng.integers(low, high + 1)), len(tokens))
    last = len(tokens) - length
    start = {"start": 0, "end": last}.get(where, int(rng.integers(0, last + 1)))
    if where == "middle" and last >= 2:
        start = int(rng.integers(1, last))
    said = tokens[start : start + length]
    long_words = [i for i, w in enumerate(said) if len(w) >= 5]
    if error == "misheard" and long_words:
        i = long_words[int(rng.integers(len(long_words)))]
        word = said[i]
        said[i] = word[:-1] if rng.random() < 0.5 else word[:2] + word[1:]
    elif error == "dropped" and len(said) > 4:
        del said[int(rng.integers(1, len(said) - 1))]
    elif error == "inserted":
        said.insert(int(rng.integers(1, len(said))), _pick(rng, ("uh", "the", "and", "a")))
    return text, " ".join(said)


@cache
def _topics_for(template: str) -> tuple[str, tuple[_Topic, ...]]:
    """The template without its kinds prefix, and the topics that have what it draws on."""
    kinds = _KINDS.match(template)
    if kinds:
        template = template[kinds.end() :]
    fields = _topic_fields(template)
    topics = tuple(
        t for t in TOPICS if all(_has(t, f) for f in fields) and (not kinds or t.kind in kinds.group(1).split("|"))
    )
    if "celsius" in template:
        topics = tuple(t for t in topics if t.temperature)
    return template, topics


def _example(category: str, wording: str, template: str, rng: np.random.Generator, question_kind: str = "") -> Example:
    playing, decision = CATEGORIES[category]
    template, topics = _topics_for(template)
    fields = _topic_fields(template)
    questions = [q for q in QUESTIONS if q.kind == question_kind]
    robot, history = "", ()
    for _ in range(50):
        topic = _pick(rng, topics)
        question = _pick(rng, questions) if category == "answer_idle" else None
        text, new_words = _fill(template, rng, topic, question)
        if playing:
            robot = topic.text if fields else _in_progress(topic.text, rng)
            history = _playing_history(topic, rng)
        elif question is not None:
            robot = question.text
            lead = (("user", question.lead),) if question.lead else ()
            history = (*lead, ("assistant", question.text))
        else:
            robot, history = _idle_context(category, rng)
        ours = _content(robot)
        if category in UNRELATED and _content(text) & ours:
            continue
        if any(_content(w) & ours for w in new_words):
            continue
        break
    if category not in {"backchannel", "filler", "laughter", "wake_word"}:
        text = _with_opener(text, category, rng)
    text = _surface(text, rng)
    return Example(text, playing, robot, history, category, decision, wording)


def _echo_example(index: int, rng: np.random.Generator) -> Example:
    topic = _pick(rng, TOPICS)
    robot, text = _echo(topic, ECHO_FAMILIES[index], rng)
    playing, decision = CATEGORIES["self_echo"]
    history = _playing_history(topic, rng)
    return Example(text, playing, robot, history, "self_echo", decision, f"self_echo/{index + 1:02d}")


def _families() -> dict[str, list[tuple[str, str]]]:
    """Category → its (wording id, template) families; answer_idle's template is "kind:template"."""
    out: dict[str, list[tuple[str, str]]] = {}
    for category in CATEGORIES:
        if category == "self_echo":
            out[category] = [(f"self_echo/{i + 1:02d}", "") for i in range(len(ECHO_FAMILIES))]
        elif category == "answer_idle":
            out[category] = [(f"answer_idle/{i + 1:02d}", f"{k}:{t}") for i, (k, t) in enumerate(ANSWERS)]
        else:
            source = IDLE_TWINS.get(category, category)
            rows = [(f"{source}/{i + 1:02d}", t) for i, t in enumerate(FAMILIES[source])]
            if category in IDLE_TWINS:
                out[category] = [(w, t) for w, t in rows if not t.startswith("~")]
            else:
                out[category] = [(w, t.lstrip("~")) for w, t in rows]
    return out


def build_corpus(seed: int = 0, per_wording: int = 12) -> list[Example]:
    """Every wording family of every category filled `per_wording` times with seeded choices."""
    rng = np.random.default_rng(seed)
    corpus: list[Example] = []
    for category, rows in _families().items():
        for index, (wording, template) in enumerate(rows):
            for _ in range(per_wording):
                if category == "self_echo":
                    corpus.append(_echo_example(index, rng))
                elif category == "answer_idle":
                    kind, body = template.split(":", 1)
                    corpus.append(_example(category, wording, body, rng, kind))
                else:
                    corpus.append(_example(category, wording, template, rng))
    return corpus
