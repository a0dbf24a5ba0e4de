"""A real child process for launcher tests: answers /healthz, then misbehaves on cue."""

from __future__ import annotations

import argparse
import os
import signal
import threading
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer


class Health(BaseHTTPRequestHandler):
    def do_GET(self) -> None:
        self.send_response(200 if self.path == "/healthz" else 404)
        self.end_headers()
        self.wfile.write(b'{"healthy": true}')

    def log_message(self, *args: object) -> None:
        pass


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--port", type=int, required=True)
    parser.add_argument("--exit-after", type=float, help="exit with --status after this many seconds")
    parser.add_argument("--status", type=int, default=3)
    parser.add_argument("--ignore-sigterm", action="store_true", help="only SIGKILL ends it")
    parser.add_argument("--crash-on-start", action="store_true", help="exit with --status before serving")
    args = parser.parse_args()
    if args.crash_on_start:
        print("fake service crashing on start", flush=True)
        os._exit(args.status)
    stop = threading.Event()
    signal.signal(signal.SIGTERM, signal.SIG_IGN if args.ignore_sigterm else lambda *_: stop.set())
    server = ThreadingHTTPServer(("127.0.0.1", args.port), Health)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    print(f"fake service up on port {args.port}", flush=True)
    if stop.wait(args.exit_after):
        print("fake service stopping on SIGTERM", flush=True)
        return
    print(f"fake service exiting with status {args.status}", flush=True)
    os._exit(args.status)


if __name__ == "__main__":
    main()
