"""What the addressivity classifier sees of one thing heard: hashed n-grams of it, and of its context.

A word is rarely meant for the robot or not by itself: "no way" is a listener's reaction while the robot tells a
story and an answer when it has asked something; "can you pick up the kids" is said to the robot only if
picking up children were anything it does. So every feature is emitted twice, as itself and joined with the
robot's state (speaking or silent): a linear model then learns both what a phrase means anywhere and what it
means while the robot speaks. Context adds a few named features: whether the words take up what the robot is
saying (content words shared with it), whether the robot has just asked a question, and what the person asked
last (shared content words with the history).
"""

from __future__ import annotations

from dataclasses import dataclass

from scipy import sparse
from sklearn.feature_extraction.text import HashingVectorizer

from mira_common.words import words
from models.addressivity.configuration import AddressivityConfig

# Words that say nothing about a topic: sharing them with the robot's utterance is no sign of taking it up.
FUNCTION_WORDS = frozenset((
    "a", "an", "the", "and", "or", "but", "so", "of", "to", "in", "on", "at", "for", "with", "from", "by", "about",
    "as", "is", "are", "was", "were", "be", "been", "am", "do", "does", "did", "it", "its", "it's", "this", "that",
    "these", "those", "there", "here", "i", "me", "my", "you", "your", "we", "us", "our", "he", "him", "his", "she",
    "her", "they", "them", "their", "what", "which", "who", "when", "where", "why", "how", "can", "could", "would",
    "will", "should", "just", "really", "very", "not", "no", "yes", "oh", "okay", "ok", "well", "um", "uh", "like",
    "then", "now", "too", "also", "all", "some", "any", "one",
))  # fmt: skip


# Ways of addressing a person: said first or last, set off by a comma ("Tom, …", "…, honey?"), they say who an
# utterance is for. A product's list, not the corpus's: common English first names and forms of address.
FORMS_OF_ADDRESS = frozenset((
    "honey", "sweetie", "sweetheart", "dear", "darling", "love", "babe", "baby", "kiddo", "buddy", "pal", "mate",
    "mom", "mum", "mommy", "mummy", "mother", "dad", "daddy", "father", "grandma", "granny", "grandpa", "nana",
    "son", "sis", "bro", "kids", "guys", "boys", "girls", "everyone", "everybody", "folks", "children", "sir",
    "madam", "auntie", "uncle", "chief", "boss", "dude", "man", "lads", "ladies", "team", "sunshine", "pumpkin",
))  # fmt: skip
FIRST_NAMES = frozenset((
    "james", "john", "robert", "michael", "william", "david", "richard", "joseph", "thomas", "tom", "charles",
    "chris", "christopher", "daniel", "dan", "matthew", "matt", "anthony", "mark", "paul", "steven", "steve",
    "andrew", "andy", "josh", "joshua", "kevin", "brian", "george", "tim", "timothy", "ryan", "jacob", "jake",
    "gary", "nick", "eric", "jonathan", "stephen", "larry", "justin", "scott", "frank", "ben", "benjamin", "sam",
    "samuel", "greg", "alex", "patrick", "jack", "dennis", "jerry", "tyler", "aaron", "jose", "adam", "henry",
    "nathan", "peter", "zach", "kyle", "walter", "harold", "jeremy", "ethan", "carl", "keith", "roger", "noah",
    "leo", "max", "oscar", "omar", "ravi", "hiro", "jamal", "victor", "luis", "carlos", "ali", "yusuf", "raj",
    "mary", "patricia", "jennifer", "jen", "linda", "elizabeth", "liz", "barbara", "susan", "jessica", "sarah",
    "karen", "lisa", "nancy", "betty", "sandra", "margaret", "ashley", "kim", "kimberly", "emily", "donna",
    "michelle", "carol", "amanda", "melissa", "deborah", "stephanie", "rebecca", "laura", "helen", "sharon",
    "cynthia", "kathleen", "amy", "anna", "angela", "emma", "olivia", "sophia", "mia", "chloe", "zoe", "grace",
    "lucy", "kate", "katie", "maya", "nina", "priya", "rosa", "uma", "wendy", "elena", "isabel", "carla", "julia",
    "sofia", "ella", "lily", "hannah", "claire", "rachel", "jane", "alice", "sue", "fatima", "aisha", "mei",
))  # fmt: skip
OPENERS = frozenset((
    "um", "uh", "oh", "ah", "so", "okay", "ok", "well", "hey", "hi", "hello", "and", "but", "now", "right", "alright",
    "hmm", "yeah", "look", "listen", "please", "actually",
))  # fmt: skip


# Kinds of words whose presence, or first place, says something about whom a sentence is for; the model weighs
# them (a negation opens a correction of the robot and a listener's "no way!" alike).
SIGNALS = {
    "second_person": frozenset(("you", "your", "you're", "yours", "yourself", "you've", "you'll")),
    "first_person": frozenset(("i", "me", "my", "i'm", "i've", "i'll", "i'd", "we", "us", "our")),
    "third_person": frozenset(("he", "she", "him", "her", "his", "they", "them", "their", "he's", "she's")),
    "negation": frozenset(("not", "no", "don't", "doesn't", "didn't", "won't", "can't", "isn't", "wasn't", "never",
                           "nope", "wrong", "nothing")),
    "question_word": frozenset(("what", "which", "when", "where", "why", "how", "who", "whose")),
    "auxiliary": frozenset(("can", "could", "would", "will", "do", "does", "did", "is", "are", "was", "should",
                            "shall", "may", "have", "has")),
    "contrast": frozenset(("but", "actually", "instead", "rather", "meant", "though")),
    "leave_taking": frozenset(("bye", "later", "goodbye", "text", "call", "ring", "hang", "gotta")),
    "robot_topic": frozenset(("story", "weather", "time", "timer", "music", "song", "play", "dance", "wave",
                              "joke", "tell", "explain", "repeat", "again", "slower", "louder", "shorter")),
}  # fmt: skip


@dataclass(frozen=True)
class Heard:
    """One final transcript with what the classifier may know around it."""

    transcript: str
    playing: bool  # the robot is speaking
    robot_utterance: str = ""  # what it is saying now, or said last
    history: tuple[tuple[str, str], ...] = ()  # earlier turns, (role, text), oldest first


class Featurizer:
    """`Heard` → one sparse row of hashed features (the same hashing at training and at run time)."""

    def __init__(self, config: AddressivityConfig) -> None:
        self.config = config
        self._hasher = HashingVectorizer(
            analyzer=self.features, n_features=2**config.hash_bits, alternate_sign=False, norm="l2"
        )

    @property
    def size(self) -> int:
        return 2**self.config.hash_bits

    def transform(self, heard: list[Heard]) -> sparse.csr_matrix:
        return self._hasher.transform(heard)

    def features(self, heard: Heard) -> list[str]:
        tokens = words(heard.transcript)
        plain = [*self._text(tokens, heard.transcript), *self._context(tokens, heard)]
        state = "speaking|" if heard.playing else "silent|"
        return [*plain, *(state + feature for feature in plain), state]

    def _text(self, tokens: list[str], transcript: str) -> list[str]:
        out = [f"w:{token}" for token in tokens]
        for n in range(2, self.config.word_ngrams + 1):
            out += [f"w:{' '.join(tokens[i : i + n])}" for i in range(len(tokens) - n + 1)]
        if tokens:
            out += [f"first:{tokens[0]}", f"last:{tokens[-1]}", f"first2:{' '.join(tokens[:2])}"]
        low, high = self.config.char_ngrams
        for token in tokens:
            padded = f" {token} "
            out += [f"c:{padded[i : i + n]}" for n in range(low, high + 1) for i in range(len(padded) - n + 1)]
        out.append(f"length:{min(len(tokens), 8)}")
        if transcript.rstrip().endswith("?"):
            out.append("asks")
        return out + self._address(tokens, transcript)

    @staticmethod
    def _address(tokens: list[str], transcript: str) -> list[str]:
        """Who the words name, and how the sentence begins once its openers ("um", "so", "okay") are set aside."""
        core = list(tokens)
        while core and core[0] in OPENERS:
            core.pop(0)
        out = [f"core_first:{core[0]}", f"core_first2:{' '.join(core[:2])}"] if core else ["core:empty"]
        clauses = [c.strip() for c in transcript.replace("?", ",").replace("!", ",").replace(".", ",").split(",")]
        clauses = [words(c) for c in clauses if c.strip()]
        for edge, words_at in (("lead", core[:1]), ("tail", tokens[-1:])):
            for word in words_at:
                if word in FORMS_OF_ADDRESS:
                    out.append(f"{edge}:form_of_address")
                elif word in FIRST_NAMES:
                    out.append(f"{edge}:first_name")
        if clauses and len(clauses[0]) <= 2 and set(clauses[0]) & (FORMS_OF_ADDRESS | FIRST_NAMES):
            out.append("vocative_clause_first")
        if len(clauses) > 1 and len(clauses[-1]) == 1 and clauses[-1][0] in FORMS_OF_ADDRESS | FIRST_NAMES:
            out.append("vocative_clause_last")
        present = set(tokens)
        for name, lexicon in SIGNALS.items():
            if present & lexicon:
                out.append(f"has:{name}")
        if core:
            out += [f"opens:{name}" for name, lexicon in SIGNALS.items() if core[0] in lexicon]
        return out

    @staticmethod
    def _context(tokens: list[str], heard: Heard) -> list[str]:
        content = set(tokens) - FUNCTION_WORDS
        out = []
        robot = set(words(heard.robot_utterance)) - FUNCTION_WORDS
        shared = len(content & robot)
        if shared:
            out.append(f"takes_up_robot:{min(shared, 3)}")
        if heard.robot_utterance.rstrip().endswith("?"):
            out.append("robot_asked")
        asked = [text for role, text in heard.history if role == "user"]
        if asked and content & (set(words(asked[-1])) - FUNCTION_WORDS):
            out.append("takes_up_request")
        return out
