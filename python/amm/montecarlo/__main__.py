"""`python -m amm.montecarlo STUDY.toml`."""

from .cli import main

raise SystemExit(main())
