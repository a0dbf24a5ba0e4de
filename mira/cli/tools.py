"""`mira doctor`, `mira trace summarize`, `mira protocol schema`: checking a deployment and reading its output."""

from __future__ import annotations

import argparse
from pathlib import Path

from mira.cli.output import add_json_flag, emit


def cmd_doctor(args: argparse.Namespace) -> int:
    from mira.doctor import format_results, results_json, run_checks

    results = run_checks()
    summary = results_json(results)
    emit(format_results(results), summary, args.json)
    return 0 if summary["ok"] else 1


def cmd_trace_summarize(args: argparse.Namespace) -> int:
    from mira_common.config import get_config
    from mira_common.tracing import format_table, read_events, summarize, summary_report

    rows = summarize(read_events(Path(args.path)), get_config().t_motion_ms)
    emit(format_table(rows), summary_report(rows), args.json)
    return 0


def cmd_protocol_schema(args: argparse.Namespace) -> int:
    from mira_common.protocol import export_schemas

    for path in export_schemas(Path(args.out)):
        print(path)
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    doctor = sub.add_parser("doctor", help="check models, tools, ports and config; say how to fix")
    add_json_flag(doctor)
    doctor.set_defaults(func=cmd_doctor)

    trace = sub.add_parser("trace", help="trace files").add_subparsers(dest="trace_command", required=True)
    summarize = trace.add_parser("summarize", help="P50/P90 of the paper's runtime windows (Table 3)")
    summarize.add_argument("path", help="a trace .jsonl file or a directory of them (e.g. runs/traces)")
    add_json_flag(summarize)
    summarize.set_defaults(func=cmd_trace_summarize)

    protocol = sub.add_parser("protocol", help="protocol tools").add_subparsers(dest="protocol_command", required=True)
    schema = protocol.add_parser("schema", help="export the JSON Schema of every message")
    schema.add_argument("--out", default="docs/schema", help="output directory")
    schema.set_defaults(func=cmd_protocol_schema)
