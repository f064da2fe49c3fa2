"""What several test packages share: paths, small compiler domains, a toy tuning run."""
