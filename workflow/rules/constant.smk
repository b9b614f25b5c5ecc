# Stage rules: constant (filled in by its issue).
