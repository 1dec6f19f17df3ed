"""Problems built from the model: trim (a small NLP) and optimal maneuvers (grid-free OCPs)."""
