"""Elements of the multibody model, one element type per module."""
