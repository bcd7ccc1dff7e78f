"""Plants flown by the bench."""
