"""What an editor shows: every public class, method, property and function of the package has
a docstring (the compiled ones too, beyond their signature), and the type stubs of the compiled
core (ibvs/_core.pyi) declare exactly its public names, each with a docstring."""
import ast
import inspect
import os

import ibvs
from ibvs import _core, gymnasium_env, spaces, vector

MODULES = [ibvs, _core, spaces, vector, gymnasium_env]


def documented(obj):
    doc = inspect.getdoc(obj) or ""
    if type(obj).__name__ in ("builtin_function_or_method", "instancemethod") or \
            type(obj).__name__.startswith("pybind11"):
        # pybind11: the first lines are the signature(s); a docstring follows them
        lines = [l for l in doc.splitlines() if l.strip()]
        return any("(" not in l.split(" ")[0] and not l.startswith(obj.__name__ + "(") for l in lines)
    return bool(doc.strip())


def members(module):
    for name, obj in vars(module).items():
        if name.startswith("_") or getattr(obj, "__module__", None) not in (module.__name__, "ibvs._core"):
            continue
        if inspect.isclass(obj) or callable(obj):
            yield f"{module.__name__}.{name}", obj
            if inspect.isclass(obj):
                for attr, value in vars(obj).items():
                    if attr.startswith("__") and attr != "__init__":
                        continue
                    if attr.startswith("_") and attr != "__init__":
                        continue
                    if isinstance(value, (staticmethod, classmethod)):
                        value = value.__func__
                    if callable(value) or isinstance(value, property):
                        yield f"{module.__name__}.{name}.{attr}", value


def test_every_public_class_method_and_function_has_a_docstring():
    missing = []
    for module in MODULES:
        assert (module.__doc__ or "").strip(), module.__name__
        for qualname, obj in members(module):
            if not documented(obj):
                missing.append(qualname)
    assert not missing, missing


def test_stubs_declare_the_compiled_core():
    path = os.path.join(os.path.dirname(ibvs.__file__), "_core.pyi")
    tree = ast.parse(open(path).read())
    declared = {}
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            declared[node.name] = node
        elif isinstance(node, ast.AnnAssign):
            declared[node.target.id] = node
    public = {n for n in dir(_core) if not n.startswith("_")}
    assert public == set(declared), (public ^ set(declared))
    for name, node in declared.items():
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            assert ast.get_docstring(node), name
        if isinstance(node, ast.ClassDef):
            methods = {m.name for m in node.body if isinstance(m, ast.FunctionDef)}
            compiled = {m for m in vars(getattr(_core, name)) if not m.startswith("__") and
                        callable(getattr(getattr(_core, name), m))}
            assert compiled <= methods | {"__init__"}, (name, compiled - methods)
