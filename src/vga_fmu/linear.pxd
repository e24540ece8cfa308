# Types of vga_fmu/linear.py for the compiled path (Cython, pure-Python mode): the .py is
# the one implementation, this file only declares C types.
cimport cython

@cython.locals(s=double, i=Py_ssize_t, ai=double, bi=double)
cpdef double dot(object a, object b)
@cython.locals(r=Py_ssize_t)
cpdef list affine(object P, object x, object G, object w)
@cython.locals(i=Py_ssize_t, a=double, xi=double, b=double)
cpdef bint within(object lo, object x, object hi)
