"""The five MIRA services, each an asyncio shell over a sans-I/O core.

They talk over WebSocket and UDP, never by import (an import-linter contract in pyproject.toml)."""
