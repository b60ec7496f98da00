"""strategy package (built in a later issue)."""
