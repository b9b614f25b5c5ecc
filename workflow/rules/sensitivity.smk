# Stage rules: sensitivity (filled in by its issue).
