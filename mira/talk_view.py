"""How `mira talk` shows a conversation: readable lines for a person, or JSON lines for scripts.

The readable view shows what CORTEX heard and decided, the robot's words on one line per response as they
stream in, its tool calls and the barge-ins; it leaves out the bookkeeping (VAD, partial transcripts,
audio ends), which the JSON view keeps: every event CORTEX sent, one object per line, as it arrived.
"""

from __future__ import annotations

import json
import re
import sys
from pathlib import Path
from typing import Any, Protocol, TextIO

LABEL_WIDTH = 11  # the longest label ("barge-in") and a gap: every line's text starts in one column
LINE_BREAKS = re.compile(r"\s*[\r\n]\s*")  # a paragraph break in a reply becomes one space


class TalkView(Protocol):
    def typed(self, text: str) -> None: ...
    def event(self, event: dict[str, Any]) -> None: ...
    def saved(self, response_id: int, path: Path) -> None: ...
    def close(self) -> None: ...


def call_text(name: str, arguments: dict[str, Any]) -> str:
    return f"{name}({', '.join(f'{key}={json.dumps(value, ensure_ascii=False)}' for key, value in arguments.items())})"


class ReadableView:
    """Lines for a person; the robot's words grow on their line until its response ends."""

    def __init__(self, out: TextIO | None = None) -> None:
        self.out = out or sys.stdout  # looked up now, not at import: the stream may have been replaced since
        self._words: int | None = None  # the response whose words are on the unfinished last line
        self._has_cue = self._has_text = False  # what that line holds so far
        self._held = ""  # trailing blanks, written only before the next word: the line ends with a word
        self._resumed: set[int] = set()  # responses whose words go on from an earlier line (or response)

    def typed(self, text: str) -> None:
        self._line("you", text)

    def saved(self, response_id: int, path: Path) -> None:
        self._line("saved", f"r{response_id} audio in {path}")

    def close(self) -> None:
        self._end_words()

    def event(self, event: dict[str, Any]) -> None:
        kind, response_id = event["type"], event.get("response_id")
        match kind:
            case "session":
                self._line("session", event["session_id"])
            case "transcript" if event["final"]:
                self._line("you", event["text"])
            case "decision":
                rule = f": {event['rule']}" if event.get("rule") else ""
                reason = f" — {event['reason']}" if event.get("reason") else ""
                self._line("decided", f"{event['decision']} ({event['basis']}{rule}){reason}")
            case "response_start" if event.get("continuation"):
                self._resumed.add(response_id)
            case "cue":
                self._open_words(response_id)
                fallback = ", fallback" if event["fallback"] else ""
                self._write(f"{' ' if self._has_text else ''}[{event['cue']}{fallback}]")
                self._has_cue = True
            case "text_delta":
                self._words_of(response_id, event["text"])
            case "tool_call" if event.get("result") is None:
                self._line("tool", call_text(event["name"], event["arguments"]))
            case "tool_call":
                self._line("tool", f"{event['name']} → {json.dumps(event['result'], ensure_ascii=False)}")
            case "tts_stop":
                self._line("barge-in", f"the robot stops speaking (r{response_id})")
            case "tts_pause":
                self._line("paused", f"r{response_id}: you spoke over the robot")
            case "tts_resume":
                self._line("resumed", f"r{response_id}")
            case "response_end":
                self._end_words()
                if event["status"] != "completed":
                    reason = f": {event['reason']}" if event.get("reason") else ""
                    self._line("ended", f"r{response_id} {event['status']}{reason}")
            case "error":
                self._line("error", f"{event['code']}: {event['message']}")

    def _words_of(self, response_id: int, text: str) -> None:
        self._open_words(response_id)
        text = LINE_BREAKS.sub(" ", self._held + text)  # one line per response
        if not self._has_text:  # the line starts with a word, one space after the cue
            text = text.lstrip()
        words = text.rstrip()
        self._held = text[len(words) :]
        if not words:
            return
        if not self._has_text and self._has_cue:
            words = f" {words}"
        self._has_text = True
        self._write(words)

    def _open_words(self, response_id: int) -> None:
        if self._words == response_id:
            return
        self._end_words()
        self._write(f"{'robot'.ljust(LABEL_WIDTH)}{'… ' if response_id in self._resumed else ''}")
        self._words, self._has_cue, self._has_text, self._held = response_id, False, False, ""
        self._resumed.add(response_id)  # a later line of the same response goes on from this one

    def _end_words(self) -> None:
        if self._words is not None:
            self._write("\n")
            self._words = None

    def _write(self, text: str) -> None:
        self.out.write(text)
        self.out.flush()

    def _line(self, label: str, text: str) -> None:
        self._end_words()
        self._write(f"{label.ljust(LABEL_WIDTH)}{text}\n")


class JsonLinesView:
    """One JSON object per line: each event as CORTEX sent it, plus `text_input` (what was typed) and `saved`."""

    def __init__(self, out: TextIO | None = None) -> None:
        self.out = out or sys.stdout  # looked up now, not at import

    def typed(self, text: str) -> None:
        self._write({"type": "text_input", "text": text})

    def event(self, event: dict[str, Any]) -> None:
        self._write(event)

    def saved(self, response_id: int, path: Path) -> None:
        self._write({"type": "saved", "response_id": response_id, "path": str(path)})

    def close(self) -> None:
        self.out.flush()

    def _write(self, record: dict[str, Any]) -> None:
        self.out.write(json.dumps(record, ensure_ascii=False) + "\n")
        self.out.flush()
