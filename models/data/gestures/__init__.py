"""Procedural co-speech gestures for the S1 from any speech audio: strokes on prosodic peaks, rests in pauses.

Why: BEAT is not reachable here, so the synthetic corpus needs motion whose rhythm follows its speech; the same
generator is the non-learned baseline ROSCO is compared against. It reads only the audio (any audio: speech,
noise bursts, clicks), through the very features ROSCO sees, so frame k of the motion is frame k of
`models.rosco.features.extract_features`.

How, in order, one module a step (import from the module; this package re-exports nothing):

1. `prosody`: speech, pauses, loudness and salience peaks (the candidate beats) from ROSCO's features.
2. `strokes`: what a plan is made of: strokes on beats, grouped into gesture units (one arm, or both, from rest
   to rest), drawn from the joint-space gesture library in `shapes`.
3. `trajectory`: quintic knots (minimum-jerk, V-shaped speed at each beat, bows and loops) and the circles of
   rolling units.
4. `timing`: the motion's clock (`onset_clock`), which slows briefly after every onset in speech.
5. `safety`: every frame inside the margined joint limits, below the speed bound and clear of self-collision;
   faulty strokes shrink, change shape, then are dropped until the result passes.

`generator.ProceduralGestureGenerator` runs them in that order: audio → S1 joint trajectory.

Amplitudes scale every pose toward home, so a shrinking gesture converges on a safe pose. Grippers stay at home.
"""

import mira_common  # noqa: F401  (first: it sets MuJoCo's GL backend and BLAS threads before they load)
