# Stage rules: bench (filled in by its issue).
