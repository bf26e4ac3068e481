"""The contract between the stages: what each file holds and the rules every reader applies."""
