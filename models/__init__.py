"""ROSCO (streaming co-speech diffusion) and the motion data it trains on; imports only mira_common."""
