# Types of vga_fmu/drive.py for the compiled path (Cython, pure-Python mode): the .py is
# the one implementation, this file only declares C types (docs/model.md, "Compiled
# per-step code").
cimport cython
from libc cimport math  # math.exp, math.copysign, ... of the .py become C calls

cpdef double _beta(double omega_m, double F_c, double F_s, double omega_s, double s0)
cpdef double _z_dot(double omega_m, double z, double F_c, double F_s, double omega_s, double s0)
cpdef double _M_fric(double omega_m, double z, double s0, double s1, double s2, double F_c,
                     double F_s, double omega_s)
@cython.locals(b=double, z_ss=double, k=double, e=double, mean=double)
cdef (double, double) _z_update_mean(double omega_m, double z, double h, double F_c, double F_s,
                                     double omega_s, double s0)

cdef class Drive:
    cdef public object motor, friction
    cdef public double dt_max, I, gamma, gamma_dot, z
    cdef public double _K, _R, _L, _i, _J
    cdef public bint _fr
    cdef public double _s0, _s1, _s2, _F_c, _F_s, _omega_s
    cdef public double _h, _hs, _el, _el_mean, _el2
    cdef public double E_cu, E_fric
    cdef public long _n
    cpdef list get_state(self)
    @cython.locals(K=double, R=double, i=double, J=double, L=double, fr=bint, s0=double,
                   s1=double, s2=double, F_c=double, F_s=double, omega_s=double, n=long,
                   hs=double, el=double, el_mean=double, el2=double, E_cu=double,
                   E_fric=double, c=double, I=double, g=double, gd=double,
                   z=double, mf=double, w=double, wm=double, z_new=double, z_mean=double,
                   I_ss=double, I_mean=double, gd_new=double, _=long)
    cpdef step(self, double U, double M_d, double h)
