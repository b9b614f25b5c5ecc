# Stage rules: profiles (filled in by its issue).
