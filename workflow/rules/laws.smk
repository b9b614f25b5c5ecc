# Stage rules: laws (filled in by its issue).
