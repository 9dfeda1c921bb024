# envsim: see docs/architecture.md
