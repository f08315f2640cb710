"""The type stub covers the public API exactly: every name in __all__ and every public
attribute of Vehicle and Flight, and nothing the module lacks."""

import ast
import pathlib

import rocketsim

STUB = pathlib.Path(rocketsim.__file__).with_name("__init__.pyi")


def stub_names():
    tree = ast.parse(STUB.read_text())
    top, classes = set(), {}
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            top.add(node.name)
        if (
            isinstance(node, ast.AnnAssign)
            and isinstance(node.target, ast.Name)
            and not node.target.id.startswith("__")
        ):
            top.add(node.target.id)
        if isinstance(node, ast.ClassDef):
            classes[node.name] = {n.name for n in node.body if isinstance(n, ast.FunctionDef)}
    return top, classes


def test_the_stub_names_every_public_function_and_class():
    top, _ = stub_names()
    assert set(rocketsim.__all__) == top


def test_the_stub_covers_every_public_attribute_of_the_classes():
    _, classes = stub_names()
    for cls in (rocketsim.Vehicle, rocketsim.Flight, rocketsim.Simulation):
        public = {n for n in dir(cls) if not n.startswith("_")}
        stubbed = {n for n in classes[cls.__name__] if not n.startswith("_")}
        assert public == stubbed, cls.__name__


def test_the_version_is_the_installed_distributions():
    import importlib.metadata

    assert rocketsim.__version__ == importlib.metadata.version("rocketsim")
