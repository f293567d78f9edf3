"""What the translator could not carry over: listed once per kind, never dropped silently."""


class Gaps:
    """Untranslated things, grouped by what was left out (`kind`), with the prims it concerns."""

    def __init__(self):
        self._kinds = {}

    def add(self, kind, prim_path):
        self._kinds.setdefault(kind, [])
        if prim_path not in self._kinds[kind]:
            self._kinds[kind].append(prim_path)

    def report(self):
        """For render.json: kind -> {count, prims (the first 20)}, sorted by kind."""
        return {k: {"count": len(v), "prims": v[:20]} for k, v in sorted(self._kinds.items())}

    def line(self):
        """One line for the terminal, or None when everything was translated."""
        if not self._kinds:
            return None
        parts = ["%s (%d: %s%s)" % (k, len(v), v[0], ", ..." if len(v) > 1 else "")
                 for k, v in sorted(self._kinds.items())]
        return "mitsuba: untranslated: " + "; ".join(parts)
