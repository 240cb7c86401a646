"""Readers of the three user input formats (docs/formats.md): PDF timeline, xlsx headers, PNG."""
