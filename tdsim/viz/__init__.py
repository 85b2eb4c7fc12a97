"""Views: figures drawn from result tables (and the model's closed forms), never from a live game."""
