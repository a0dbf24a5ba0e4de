"""The synthetic set's sentences, each with the place ("|") where its incomplete twin is cut.

Every sentence is spoken whole (complete) and cut at the mark (incomplete); the words before a mark never
form a sentence of their own. Most cuts follow a function word ("what the |", "to |", "and |"), some fall
mid-clause after a content word ("How many |", "I need to buy |"), so that a rule on the last word alone
cannot label every cut. Questions, requests and statements, short and long, as a robot's user speaks them.
"""

from __future__ import annotations

from dataclasses import dataclass

CUT = "|"

MARKED = (
    "Can you tell me what the | weather is like in Berlin today?",
    "I would like to | book a table for two people tonight.",
    "What time does the | train to Munich leave tomorrow morning?",
    "Please remind me to | call my mother after lunch.",
    "How many | kilometers is it from here to the coast?",
    "My favorite kind of | music is old jazz from the fifties.",
    "Could you turn | the music down a little bit?",
    "I was thinking that we could | go for a walk in the park.",
    "Do you know if the | museum is open on Sundays?",
    "Tell me a story about | a dragon who lives in the mountains.",
    "The reason I am asking is | that my flight was cancelled.",
    "Where did I put | my keys this morning?",
    "I am not sure whether | I should take an umbrella today.",
    "What is the capital of | Australia?",
    "Set a timer for | ten minutes, please.",
    "I really enjoyed the | movie we watched last night.",
    "Can you explain how | a rainbow is formed?",
    "We are planning a trip to | Italy in the summer.",
    "Would you mind if I | opened the window?",
    "Yesterday my sister and | I cooked a big dinner for our friends.",
    "How do I get to the | nearest train station from here?",
    "I think the best way to | learn a language is to speak it every day.",
    "Is it going to | rain later this afternoon?",
    "Please add eggs, milk and | bread to my shopping list.",
    "What do you think about | robots that can cook?",
    "My brother works as a | doctor in a big hospital.",
    "Can you play some | relaxing music for me?",
    "I forgot to | water the plants before I left.",
    "When is the next | bus to the airport?",
    "The meeting has been moved to | Thursday at three o'clock.",
    "Why is the sky | blue during the day?",
    "I need to buy | a present for my father's birthday.",
    "Could you read me the | latest news about the elections?",
    "If it is sunny tomorrow we | will have a picnic by the lake.",
    "How long should I | boil an egg?",
    "I have been learning to play the | guitar for two years.",
    "What would you recommend for | dinner tonight?",
    "She told me that she | would be late for the concert.",
    "Let me know when the | laundry is finished.",
    "Which of these two | jackets looks better on me?",
    "I would love to hear more about | your favorite books.",
    "Do you remember the name of the | restaurant we went to last week?",
    "Turn on the lights in the | kitchen, please.",
    "My dog keeps barking at | the neighbors every evening.",
    "How much does a | ticket to the concert cost?",
    "I am looking for a good | restaurant near the river.",
    "Good morning, could you | help me with something?",
    "Thank you so much for | your help today.",
    "Remind me what we | talked about yesterday.",
    "Who wrote the | book about the little prince?",
)


@dataclass(frozen=True)
class Sentence:
    text: str  # as spoken, without the mark
    cut_after: int  # the incomplete twin keeps this many words

    @classmethod
    def parse(cls, marked: str) -> Sentence:
        head, mark, tail = marked.partition(CUT)
        if not mark or not head.split() or not tail.split():
            raise ValueError(f"{marked!r}: one {CUT!r} between words marks the cut")
        return cls(" ".join((head + tail).split()), len(head.split()))

    @property
    def words(self) -> list[str]:
        return self.text.split()


def sentences() -> list[Sentence]:
    return [Sentence.parse(marked) for marked in MARKED]
