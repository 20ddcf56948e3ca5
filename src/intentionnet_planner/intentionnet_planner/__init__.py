"""Map-lite hierarchical planner: site bundles, A*, DLM/LPE intentions, planner node."""
