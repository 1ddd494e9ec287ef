"""delvor.triangulate: the public 2D mesher (placeholder until the kernel lands)."""


def triangulate(loops, size=None, **options):
    raise NotImplementedError
