"""Addressivity: who an utterance heard by the robot is for, and what the turn arbiter should do with it."""
