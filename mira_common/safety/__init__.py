"""Safety on the S1's real geometry: the mink limit stack (``limits``), IK steps vetted against the clearance
(``vetted_step``) and the bridge's projection of every frame (``projector``). Import from those modules."""
