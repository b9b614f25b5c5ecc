"""Thesis figures, one module per chapter (``ch2``, ``ch3``, ...), thesis numbering."""
