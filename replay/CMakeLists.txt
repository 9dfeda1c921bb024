# replay: see docs/architecture.md
