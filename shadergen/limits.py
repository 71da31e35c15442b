"""Run-time limits of validation that the CLI states in its help (kept apart from the runner
modules so that reading them imports nothing heavy); docs/reliability.md lists every limit."""

RUN_TIMEOUT = 120.0      # seconds for one backend run (compile included); --run-timeout
START_TIMEOUT = 60.0     # seconds for a backend's worker to import its runtime, open its device
