"""Safety on the S1's real geometry: the mink limit stack (``limits``), IK steps vetted against the clearance
(``vetted_step``), the bridge's projection of every frame (``projector``) and its check of the path the
controller will execute through them (``executed_path``). Import from those modules."""
