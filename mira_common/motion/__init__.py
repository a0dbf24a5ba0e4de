"""Joint-space motion shared by the controller, which executes it, and the bridge, which checks it first: the quintic
segment (``quintic``), the streaming law that joins frames with them (``knots``) and the stop along them
(``path_stop``). Import from those modules."""
