"""sacoplan: knowledge-engineering toolkit for space-operations planning."""

__version__ = "0.1.0"
