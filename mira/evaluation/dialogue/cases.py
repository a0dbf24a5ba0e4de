"""The case file of `mira eval dialogue`: conversations, each turn with the checks it declares.

The format (YAML; `configs/eval/dialogue.yaml` is the shipped set):

    categories: {weather: "tool requests for get_weather", ...}   # every case's category is declared here
    cases:
      - id: weather-berlin
        category: weather
        turns:                                  # typed in order, in one session
          - say: What's the weather like in Berlin?
            tool: get_weather                   # this tool is called ("none": no tool is)
            args: {city: Berlin}                # ... with at least these arguments
            says: [Berlin, {result: high_c}]    # facts the spoken reply states (facts.py)
            no_bare_refusal: true               # the reply is no bare refusal (refusal.py)
            cue_in: [speak]                     # the response opens with one of these cues
            min_words: 20                       # the reply has at least this many words
            decision: REPLY                     # the turn arbiter's decision
            aside: Hey Tom, is the door locked? # spoken to someone else while the reply plays (synthesized)
            continues: true                     # ... and the reply goes on with every word it had left

A turn with an `aside` is typed like any other; once its reply has played `bench.mid_answer_s`, the aside is
streamed as microphone speech in the simulated user's voice, as a bystander's remark would reach the robot.

The checks are what a case declares, never inferred from the replies: a turn without `says` has no fact
check. A fact `{result: KEY, turn: N}` names a value of turn N's tool result (this turn's by default); that
turn must declare the tool, so a typo in the file is an error here rather than a failure at run time.
"""

from __future__ import annotations

from collections.abc import Collection, Iterator
from pathlib import Path
from typing import Any, Literal

import yaml
from pydantic import BaseModel, ConfigDict, Field, StrictFloat, StrictInt, StrictStr, ValidationError, model_validator

NO_TOOL = "none"  # `tool: none`: the turn must call no tool


class Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, populate_by_name=True)


class ResultFact(Strict):
    """A value of a tool result, e.g. `{result: high_c}`: the reply states it (rendered as `as` says)."""

    result: str = Field(min_length=1, description="a key of the tool result")
    turn: int | None = Field(None, ge=1, description="the turn (1-based) whose result it is; default: this turn")
    render: Literal["auto", "number", "text", "duration", "clock"] = Field(
        "auto",
        alias="as",
        description="how the value is said: a number in digits or words, words, a duration in seconds said in "
        "any units, an HH:MM clock on a 12- or 24-hour dial (auto: by the value's type and form)",
    )


class AnyFact(Strict):
    """One of several facts, e.g. `{any: [can't, cannot, unable]}`."""

    any: list[Fact] = Field(min_length=1)


Fact = StrictStr | StrictInt | StrictFloat | ResultFact | AnyFact
AnyFact.model_rebuild()


def result_facts(facts: Collection[Fact]) -> Iterator[ResultFact]:
    for fact in facts:
        if isinstance(fact, ResultFact):
            yield fact
        elif isinstance(fact, AnyFact):
            yield from result_facts(fact.any)


class TurnSpec(Strict):
    say: str = Field(min_length=1, max_length=4000, description="the typed turn")
    decision: Literal["IGNORE", "REPLY", "INTERRUPT_AND_REPLY"] | None = None
    tool: str | None = Field(None, description=f"the tool the turn calls; {NO_TOOL!r}: it calls none")
    args: dict[str, Any] | None = Field(None, description="arguments the call has (a subset)")
    says: list[Fact] = Field(default_factory=list)
    no_bare_refusal: bool = False
    cue_in: list[str] | None = Field(None, min_length=1)
    min_words: int | None = Field(None, ge=1)
    aside: str | None = Field(
        None, min_length=1, max_length=400, description="a remark to someone else, spoken while the reply plays"
    )
    continues: bool = Field(
        False, description="the aside is ignored and the reply goes on with the rest of its words, word for word"
    )

    @model_validator(mode="after")
    def _args_need_a_tool(self) -> TurnSpec:
        if self.args is not None and self.tool in (None, NO_TOOL):
            raise ValueError("args are checked on a call: name its tool")
        if self.continues and self.aside is None:
            raise ValueError("continues is checked after an aside: give the turn one")
        return self

    @property
    def calls_tool(self) -> bool:
        return self.tool not in (None, NO_TOOL)


class Case(Strict):
    id: str = Field(pattern=r"^[a-z0-9][a-z0-9_-]*$")
    category: str
    turns: list[TurnSpec] = Field(min_length=1)

    @model_validator(mode="after")
    def _results_of_tool_turns(self) -> Case:
        for index, turn in enumerate(self.turns, start=1):
            for fact in result_facts(turn.says):
                source = fact.turn or index
                if source > index:
                    raise ValueError(f"turn {index} states a result of turn {source}, which comes later")
                if not self.turns[source - 1].calls_tool:
                    raise ValueError(f"turn {index} states a result of turn {source}, which declares no tool")
        return self


class CaseFile(Strict):
    categories: dict[str, str] = Field(min_length=1, description="category → what its cases are about")
    cases: list[Case] = Field(min_length=1)

    @model_validator(mode="after")
    def _declared_and_unique(self) -> CaseFile:
        undeclared = sorted({case.category for case in self.cases} - set(self.categories))
        if undeclared:
            raise ValueError(f"categories used but not declared: {undeclared}")
        ids = [case.id for case in self.cases]
        repeated = sorted({case_id for case_id in ids if ids.count(case_id) > 1})
        if repeated:
            raise ValueError(f"case ids used twice: {repeated}")
        return self


def load_cases(path: Path, tools: Collection[str], cues: Collection[str]) -> CaseFile:
    """The case file at `path`, checked against the tools CORTEX has and the cue vocabulary.

    Raises ValueError (with the file's name) for anything that is not a valid case file.
    """
    try:
        cases = CaseFile.model_validate(yaml.safe_load(path.read_text()))
    except (yaml.YAMLError, ValidationError) as error:
        raise ValueError(f"{path}: {error}") from error
    for case in cases.cases:
        for index, turn in enumerate(case.turns, start=1):
            if turn.calls_tool and turn.tool not in tools:
                raise ValueError(f"{path}: {case.id} turn {index}: no tool {turn.tool!r}; tools: {sorted(tools)}")
            unknown = sorted(set(turn.cue_in or ()) - set(cues))
            if unknown:
                raise ValueError(f"{path}: {case.id} turn {index}: cues {unknown} are not in the vocabulary")
    return cases
