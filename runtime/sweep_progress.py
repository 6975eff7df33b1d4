"""A sweep's progress bar (tqdm, optional): over the checks of its plan and over its runs."""
from __future__ import annotations

PROGRESS_FROM = 500  # runs from which a progress bar is shown when ``progress`` is None


def progress_bar(progress, total, desc="sweep"):
    """The bar the ``progress`` option asks for: a tqdm bar counting ``total`` runs, named ``desc``
    (the runs: "sweep"; checking them: "plan"), or None. None (the default) shows one from
    PROGRESS_FROM runs when tqdm is installed, False never, True always (a ValueError without tqdm)."""
    if progress is False or (progress is None and total < PROGRESS_FROM):
        return None
    try:
        from tqdm.auto import tqdm
    except ImportError:
        if progress:
            raise ValueError("progress=True needs tqdm: pip install tqdm") from None
        return None
    return tqdm(total=total, unit="run", desc=desc)
