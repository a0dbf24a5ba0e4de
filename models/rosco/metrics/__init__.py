"""Motion-quality metrics of the paper's Table 2 (section 5.2), computed from robot FK positions.

Every metric starts from joint trajectories `q` (T × nq, `robot.yaml` order) replayed kinematically in
the S1's MuJoCo model; nothing is stepped. The definitions follow section 5.2; where the paper leaves a
detail open, the choice is stated at the function that makes it and used everywhere. One concept a module
(import from the module itself; this package re-exports nothing):

* `replay`: FK replay of `q` to the tracked bodies' positions in the chassis frame;
* `onsets`: the audio onsets (librosa's `onset_detect`, as the reference code) the beat metrics score against;
* `beats`: motion beats, BC and BeatAlign, and the beat-timing diagnostics (onset dip, seam beats,
  beat rate, holds);
* `fid`: FID-G, its clip features and the Fréchet distance;
* `safety`: collision rate, FK acceleration and commit-seam smoothness;
* `table`: the Table 2 row, table and paired margins, and their formatting;
* `evaluation`: every metric over prediction and reference clip sets (`evaluate_clips`).

Not in the paper: `chunk_boundary_smoothness`, `mean_acceleration`, `onset_speed_dip`, `seam_beat_share`,
`beat_rate` and `hold_share` (each says why it is there).
"""

import mira_common  # noqa: F401  (first: it sets MuJoCo's GL backend and BLAS threads before they load)
