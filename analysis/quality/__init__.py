"""The quality tools: fuzzing of the per-tick systems and the mutation
score of the core math."""
