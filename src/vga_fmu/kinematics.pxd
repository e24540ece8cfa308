# Types of vga_fmu/kinematics.py for the compiled path (Cython, pure-Python mode).
cimport cython
from libc cimport math  # math.sin, math.sqrt, ... of the .py become C calls

@cython.locals(sa=double, ca=double, sg=double, u=double, v=double)
cdef (double, double, double) _terms_of(double alpha, double gamma, double la, double lb,
                                        double h0)

@cython.locals(eps=double)
cpdef double _V_of(double ls2, double l_s0, double c_a, double F_s0)

cdef class Kinematics:
    cdef public object p
    cdef public double _la, _lb, _h0, _l, _c_a, _l_s0, _F_s0
    @cython.locals(ls2=double, A1=double, A2=double, ls=double, S=double, k=double)
    cpdef (double, double, double, double) _forces(self, double alpha, double gamma)
    @cython.locals(F=double, Md=double, _=double)
    cpdef (double, double) forces(self, double alpha, double gamma)
    @cython.locals(ls2=double, A1=double, A2=double)
    cpdef double potential(self, double alpha, double gamma)
    @cython.locals(g=double)
    cpdef (double, double) force_range(self, double alpha, double gamma_max)
