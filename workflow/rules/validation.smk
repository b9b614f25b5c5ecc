# Stage rules: validation (filled in by its issue).
