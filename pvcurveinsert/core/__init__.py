"""The curve-insertion engine on plain numpy arrays (numpy and stdlib only)."""
