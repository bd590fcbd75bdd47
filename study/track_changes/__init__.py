"""Where the track changes: hanging sleepers and transition zones on the route (model.md 2e)."""
