# (filled in by its work; issue 8)
