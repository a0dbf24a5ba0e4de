"""The MIRA application: the `mira` command and what it runs on top of the services.

Layers, each importing only those below it (enforced by the import contracts in pyproject.toml):
`mira` (this package) → `services` → `models` → `mira_common`.
"""
