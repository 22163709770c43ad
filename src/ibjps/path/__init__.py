"""Path post-processing: line of sight, pruning, smoothing, metrics."""
