"""`mira eval dialogue`: a fixed set of typed conversations with the real CORTEX, each turn checked.

- `cases.py`: the case file (`configs/eval/dialogue.yaml`) — each turn's words and the checks it declares.
- `transcript.py`: what one turn produced, collected from CORTEX's client events.
- `facts.py`: the facts a reply must state: words, numbers (digits or words), a tool result's value.
- `refusal.py`: what counts as a bare refusal.
- `checks.py`: each declared check on a transcript.
- `runner.py`: one session per case, typed turns, over CORTEX's client WebSocket (started here, or at --url).
- `report.py`: one line per case, pass rates per category and overall.
"""
