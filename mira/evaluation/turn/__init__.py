"""`mira eval turn`: when does the user's turn end? A fixed silence against the end-of-turn model, on pauses
whose right answer is known.

- `sentences.py`: the synthetic sentences, each with the place its incomplete twin is cut.
- `speakers.py`: Piper and espeak-ng speech with the boundary before every word, from the engines themselves.
- `synthetic.py`: complete and cut utterances with the silence after them, cached under runs/.
- `words.py`: faster-whisper word timestamps (BEAT's transcripts).
- `beat.py`: the pauses of BEAT's monologue takes, found by the VAD, labelled from the transcript.
- `pauses.py`: one labelled pause.
- `methods.py`: silence, smart_turn and a transcript rule, each deciding when a pause ends the turn.
- `report.py`: false cut-offs, late and missed ends, end delay and inference time per source and method.
- `command.py`: build the set, decide, report.
"""
