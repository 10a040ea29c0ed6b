"""``python -m rki_sim_bridge.core WORLD...``: check world files for consistency."""

from .world_check import main

raise SystemExit(main())
