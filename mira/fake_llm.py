"""A scripted OpenAI-compatible HTTP server on loopback: a real protocol peer for CORTEX's backends.

It speaks `POST /v1/chat/completions` (streaming server-sent events, text and tool-call deltas, or a
plain completion) and `POST /v1/audio/transcriptions`. Replies are chosen by rules: the first rule
whose key occurs in the request's last message wins, else the default. Every request is recorded.
"""

from __future__ import annotations

import asyncio
import json
import socket
import threading
import time
from dataclasses import dataclass, field
from typing import Any

import uvicorn
from fastapi import FastAPI, Request
from fastapi.responses import JSONResponse, StreamingResponse


@dataclass
class ScriptedReply:
    chunks: list[str] = field(default_factory=list)  # content deltas, in order
    tool_calls: list[tuple[str, dict[str, Any]]] = field(default_factory=list)  # (name, arguments)
    status: int = 200
    chunk_delay_s: float = 0.0
    first_delay_s: float = 0.0  # before the first content chunk: a fixed time to first token
    broken: bool = False  # end the stream with a malformed event


@dataclass
class FakeOpenAI:
    rules: list[tuple[str, ScriptedReply]] = field(default_factory=list)
    default: ScriptedReply = field(default_factory=lambda: ScriptedReply(["<motion:speak> ", "Hello ", "there."]))
    transcription: str = ""
    requests: list[dict[str, Any]] = field(default_factory=list)
    model: str = "fake-model"

    def __post_init__(self) -> None:
        self.app = FastAPI()
        self.app.post("/v1/chat/completions")(self._chat)
        self.app.post("/v1/audio/transcriptions")(self._transcribe)
        self.app.get("/v1/models")(self._models)
        self._server: uvicorn.Server | None = None
        self._thread: threading.Thread | None = None
        self.base_url = ""

    # --- lifecycle ---------------------------------------------------------------------------

    def start(self) -> str:
        with socket.socket() as sock:
            sock.bind(("127.0.0.1", 0))
            port = sock.getsockname()[1]
        config = uvicorn.Config(self.app, host="127.0.0.1", port=port, log_level="warning", lifespan="off")
        self._server = uvicorn.Server(config)
        self._thread = threading.Thread(target=self._server.run, daemon=True)
        self._thread.start()
        deadline = time.monotonic() + 10
        while not self._server.started:
            if time.monotonic() > deadline:
                raise RuntimeError("fake OpenAI server did not start")
            time.sleep(0.01)
        self.base_url = f"http://127.0.0.1:{port}/v1"
        return self.base_url

    def stop(self) -> None:
        if self._server is not None:
            self._server.should_exit = True
        if self._thread is not None:
            self._thread.join(timeout=5)

    def __enter__(self) -> FakeOpenAI:
        self.start()
        return self

    def __exit__(self, *_: object) -> None:
        self.stop()

    # --- endpoints ---------------------------------------------------------------------------

    def _reply_for(self, body: dict[str, Any]) -> ScriptedReply:
        messages = body.get("messages") or [{}]
        last = json.dumps(messages[-1])
        return next((reply for key, reply in self.rules if key in last), self.default)

    async def _chat(self, request: Request) -> Any:
        body = await request.json()
        self.requests.append({"path": "chat", "body": body, "headers": dict(request.headers)})
        reply = self._reply_for(body)
        if reply.status != 200:
            return JSONResponse({"error": {"message": "scripted failure"}}, status_code=reply.status)
        if not body.get("stream"):
            message: dict[str, Any] = {"role": "assistant", "content": "".join(reply.chunks)}
            choice = {"index": 0, "message": message, "finish_reason": "stop"}
            return {"id": "cmpl-1", "object": "chat.completion", "model": self.model, "choices": [choice]}
        return StreamingResponse(self._events(reply), media_type="text/event-stream")

    async def _events(self, reply: ScriptedReply) -> Any:
        def event(delta: dict[str, Any], finish: str | None = None) -> str:
            choice = {"index": 0, "delta": delta, "finish_reason": finish}
            chunk = {"id": "cmpl-1", "object": "chat.completion.chunk", "model": self.model, "choices": [choice]}
            return f"data: {json.dumps(chunk)}\n\n"

        yield event({"role": "assistant", "content": ""})
        await asyncio.sleep(reply.first_delay_s)
        for text in reply.chunks:
            await asyncio.sleep(reply.chunk_delay_s)
            yield event({"content": text})
        for index, (name, arguments) in enumerate(reply.tool_calls):
            encoded = json.dumps(arguments)
            half = len(encoded) // 2  # arguments arrive in fragments, as real servers send them
            function = {"name": name, "arguments": encoded[:half]}
            first = {"index": index, "id": f"call_{index}", "type": "function", "function": function}
            yield event({"tool_calls": [first]})
            yield event({"tool_calls": [{"index": index, "function": {"arguments": encoded[half:]}}]})
        if reply.broken:
            yield "data: {not json\n\n"
            return
        yield event({}, "tool_calls" if reply.tool_calls else "stop")
        yield "data: [DONE]\n\n"

    async def _transcribe(self, request: Request) -> Any:
        body = await request.body()
        self.requests.append({"path": "transcriptions", "bytes": len(body), "headers": dict(request.headers)})
        return {"text": self.transcription}

    async def _models(self) -> Any:
        return {"object": "list", "data": [{"id": self.model, "object": "model"}]}
