"""Only the C extension lives here; everything else about the package is in pyproject.toml.

`muybridge.ge._cmapper` is the GE mapper's fast path (see muybridge/ge/mapper.py). It is
required: a machine without a C compiler fails here, loudly, rather than mapping 2-3x slower.
"""

from setuptools import Extension, setup

setup(
    ext_modules=[
        Extension(
            "muybridge.ge._cmapper",
            ["optimizer/muybridge/ge/_cmapper.c"],
            extra_compile_args=["-Wextra", "-Wno-missing-field-initializers"],
        )
    ]
)
