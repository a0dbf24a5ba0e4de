"""`mira eval speech`: whether the tool answers the robot speaks are heard right (TTS, then ASR, as a listener)."""
