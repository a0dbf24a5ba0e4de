"""The checks a case declares, run on what its turns produced.

Each turn is checked for what its spec declares and nothing else, plus one check every turn has:
`answered` — the robot's response to it ended (a turn with no response, or one still running when the
wait ran out, has no words to judge). String arguments match when the expected words occur in the
actual value ("Tokyo" matches "Asia/Tokyo", any case); numbers match numerically (300 is 300.0).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass
from typing import Any

from mira.evaluation.dialogue.cases import NO_TOOL, Case, TurnSpec
from mira.evaluation.dialogue.facts import has_words, judge, words
from mira.evaluation.dialogue.refusal import is_bare_refusal
from mira.evaluation.dialogue.transcript import ToolUse, TurnTranscript

ENDED = ("completed", "failed", "aborted")  # response_end statuses: the response is over, its words are final


@dataclass(frozen=True)
class CheckResult:
    check: str
    ok: bool
    detail: str = ""


@dataclass(frozen=True)
class TurnResult:
    spec: TurnSpec
    transcript: TurnTranscript
    checks: tuple[CheckResult, ...]

    @property
    def passed(self) -> bool:
        return all(check.ok for check in self.checks)

    def as_dict(self) -> dict[str, Any]:
        return {**self.transcript.as_dict(), "passed": self.passed, "checks": [asdict(c) for c in self.checks]}


@dataclass(frozen=True)
class CaseResult:
    case: Case
    turns: tuple[TurnResult, ...]

    @property
    def passed(self) -> bool:
        return len(self.turns) == len(self.case.turns) and all(turn.passed for turn in self.turns)

    def failures(self) -> list[str]:
        """Each failed check, as "turn N check: detail"."""
        return [
            f"turn {index} {check.check}: {check.detail}" if len(self.turns) > 1 else f"{check.check}: {check.detail}"
            for index, turn in enumerate(self.turns, start=1)
            for check in turn.checks
            if not check.ok
        ]

    def as_dict(self) -> dict[str, Any]:
        return {
            "id": self.case.id, "category": self.case.category, "passed": self.passed, "failures": self.failures(),
            "turns": [turn.as_dict() for turn in self.turns],
        }  # fmt: skip


def check_case(case: Case, transcripts: Sequence[TurnTranscript]) -> CaseResult:
    turns = tuple(
        TurnResult(spec, transcripts[index], check_turn(spec, transcripts, index))
        for index, spec in enumerate(case.turns[: len(transcripts)])
    )
    return CaseResult(case, turns)


def check_turn(spec: TurnSpec, transcripts: Sequence[TurnTranscript], index: int) -> tuple[CheckResult, ...]:
    """The checks of turn `index` (0-based): `answered`, then those its spec declares, in a fixed order."""
    turn = transcripts[index]
    checks = [CheckResult("answered", turn.status in ENDED, turn.status)]
    if spec.decision is not None:
        checks.append(CheckResult("decision", turn.decision == spec.decision, f"{turn.decision}"))
    if spec.tool is not None:
        checks.append(_tool(spec.tool, turn.tools))
    if spec.args is not None and spec.tool is not None:
        checks.append(_args(spec.tool, spec.args, turn.tools))
    if spec.says:
        judged = [judge(fact, turn.said, transcripts, index) for fact in spec.says]
        missing = [j.shown for j in judged if not j.ok]
        stated = ", ".join(j.shown for j in judged)
        checks.append(CheckResult("says", not missing, f"missing {'; '.join(missing)}" if missing else stated))
    if spec.no_bare_refusal:
        checks.append(_not_bare(turn.said))
    if spec.cue_in is not None:
        checks.append(CheckResult("cue_in", turn.cue in spec.cue_in, f"{turn.cue} (allowed: {', '.join(spec.cue_in)})"))
    if spec.min_words is not None:
        count = len(words(turn.said))
        checks.append(CheckResult("min_words", count >= spec.min_words, f"{count} words (at least {spec.min_words})"))
    if spec.continues:
        checks.append(_continues(turn))
    return tuple(checks)


def _continues(turn: TurnTranscript) -> CheckResult:
    aside = turn.aside
    if aside is None:
        return CheckResult("continues", False, "the aside was never spoken: the reply ended first")
    if aside.decision not in ("IGNORE", None):
        return CheckResult("continues", False, f"the aside was taken for a turn: {aside.decision}")
    return CheckResult("continues", aside.kept, aside.detail)


def _calls(tools: Sequence[ToolUse]) -> str:
    return ", ".join(f"{t.name}({t.arguments})" for t in tools) or "no call"


def _tool(expected: str, tools: Sequence[ToolUse]) -> CheckResult:
    if expected == NO_TOOL:
        return CheckResult("tool", not tools, _calls(tools))
    return CheckResult("tool", any(t.name == expected for t in tools), _calls(tools))


def argument_matches(expected: Any, actual: Any) -> bool:
    if isinstance(expected, bool) or isinstance(actual, bool) or expected is None:
        return type(expected) is type(actual) and expected == actual  # True is not 1 here
    if isinstance(expected, int | float):
        try:
            return abs(float(actual) - float(expected)) < 1e-6
        except (TypeError, ValueError):
            return False
    if isinstance(expected, str) and isinstance(actual, str):
        return has_words(actual, expected) if words(expected) else expected == actual
    return expected == actual


def _args(name: str, expected: dict[str, Any], tools: Sequence[ToolUse]) -> CheckResult:
    call = next((t for t in tools if t.name == name), None)
    if call is None:
        return CheckResult("args", False, f"no {name} call")
    wrong = [
        key
        for key, value in expected.items()
        if key not in call.arguments or not argument_matches(value, call.arguments[key])
    ]
    detail = f"{call.arguments} (expected {expected})"
    return CheckResult("args", not wrong, detail)


def _not_bare(said: str) -> CheckResult:
    if not words(said):
        return CheckResult("no_bare_refusal", False, "said nothing")
    bare = is_bare_refusal(said)
    return CheckResult("no_bare_refusal", not bare, "a bare refusal" if bare else "not a refusal")
