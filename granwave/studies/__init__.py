"""End-to-end studies and the reference decks."""
