"""Where the package finds its data files."""

from pathlib import Path

_HERE = Path(__file__).resolve().parent


def bundled_model_path() -> str:
    """The bundled metric, data/models/default.srm of the repository.

    An installed package (``pip install .``) carries it as package data,
    spatialrel/data/default.srm; the build tree's package gets a copy at the
    same place; a package imported straight from a source checkout
    (python/spatialrel/) finds it in the checkout's data/models/.
    """
    candidates = [
        _HERE / "data" / "default.srm",
        _HERE.parent.parent / "data" / "models" / "default.srm",
    ]
    for path in candidates:
        if path.is_file():
            return str(path)
    from ._core import IoError

    error = IoError(
        f"{candidates[0]}: the bundled model is not installed with the package "
        "(nor found in a source checkout); pass a model file to Model.load(path)"
    )
    error.path = str(candidates[0])
    error.problem = "the bundled model is not installed with the package"
    raise error
