"""reduce package."""
