"""numpydoc's docstring template compiled once per builder, not once per docstring (a Sphinx
extension).

numpydoc renders every docstring through a Jinja template, and its ``get_doc_object`` makes a
new Jinja environment and compiles that template at every call: once for each documented
object's signature and once for its docstring, about 2,500 times on this site, a tenth of the
build. :func:`get_doc_object` is numpydoc's function with the template compiled once per
builder (and once for the calls without one, numpydoc's signatures); the rendering is
numpydoc's own. It is handed to numpydoc the way numpydoc's ``setup`` takes one (its
``get_doc_object_`` argument sets the function numpydoc calls), so it must be listed after
``numpydoc``. Written by hand: numpydoc has no option to keep its template.
"""

from __future__ import annotations

import os

import numpydoc.numpydoc
from jinja2 import FileSystemLoader
from jinja2.sandbox import SandboxedEnvironment
from numpydoc import docscrape_sphinx as ds
from sphinx.jinja2glue import BuiltinTemplateLoader

#: The template numpydoc renders a docstring with.
TEMPLATE = "numpydoc_docstring.rst"
_DIRS = [os.path.join(os.path.dirname(ds.__file__), "templates")]
_templates: dict = {}  # builder (or None) -> its compiled template


def template(builder=None):
    """numpydoc's template as its ``get_doc_object`` loads it for ``builder`` (the builder's
    template path first, then numpydoc's; numpydoc's alone without a builder), compiled on
    the first call for that builder."""
    if builder not in _templates:
        if builder is None:
            loader = FileSystemLoader(_DIRS)
        else:
            loader = BuiltinTemplateLoader()
            loader.init(builder, dirs=_DIRS)
        _templates[builder] = SandboxedEnvironment(loader=loader).get_template(TEMPLATE)
    return _templates[builder]


def get_doc_object(obj, what=None, doc=None, config=None, builder=None):
    """numpydoc's ``get_doc_object`` (the same arguments and object) with the template of
    :func:`template`."""
    config = {} if config is None else config
    config["template"] = template(builder)
    return ds.get_doc_object_orig(obj, what=what, doc=doc, config=config,
                                  class_doc=ds.SphinxClassDoc, func_doc=ds.SphinxFunctionDoc,
                                  obj_doc=ds.SphinxObjDoc)


def _forget(app, exception) -> None:
    _templates.pop(app.builder, None)


def setup(app):
    """Hand :func:`get_doc_object` to numpydoc (set up first) and drop the builder's template
    when the build ends."""
    app.setup_extension("numpydoc")
    numpydoc.numpydoc.get_doc_object = get_doc_object
    app.connect("build-finished", _forget)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
