"""Experiments: the paper's tables and figures, benchmark runners."""
