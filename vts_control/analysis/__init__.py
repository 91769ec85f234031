"""Analysis and figures (matplotlib lives here and nowhere in the core)."""
