"""Numerical methods: NLP solution (IPOPT), transcription, continuation, re-simulation."""
