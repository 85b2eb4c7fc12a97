"""Input and output around the game: scenario files, Parquet records, the sweep runner."""
