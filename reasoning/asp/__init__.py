"""The ASP engine: commented clingo encodings (``*.lp`` here) and a small driver."""
