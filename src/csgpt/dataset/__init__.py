"""From verified parts to training pairs: dedupe, orderings, cuts, scripts, Parquet shards."""
