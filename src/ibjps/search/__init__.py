"""Global search: one compiled loop, expansion policies, heuristics and presets."""
