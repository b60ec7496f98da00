"""vision package (built in a later issue)."""
