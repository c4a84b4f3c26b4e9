"""Peer learners run on synloco's env for comparison (optional extras)."""
