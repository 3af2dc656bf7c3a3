"""The runtime: consumes only generated/ and the compiled libraries (models, analyses, control, reports, CLI)."""
