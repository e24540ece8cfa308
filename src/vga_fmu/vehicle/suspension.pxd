# Types of vga_fmu/vehicle/suspension.py for the compiled path (Cython, pure-Python mode).
cimport cython

cdef class FullCarControl:
    cdef public object p, g
    cdef public double c_sky, k_level, T_level, ki_level, F_level_max, k_att, ki_att, F_att_max, k_ff
    cdef public double roll_split_f
    cdef public double F_nom, F_min, F_max, L, S_z, S_th, S_ph
    cdef public tuple mh, bounds
    cdef public double h_f, F_Iz, M_Iy, M_Ix
    cdef public bint ride_model
    cdef public list F_m, F_m_prev, u_prev, x_w
    cdef public object K, _memo
    cdef public dict _decay, _steps
    cdef public double dt_ride, _omega_act
    cdef public double _a_f, _b_r, _t_f, _t_r, _MR
    cpdef list get_state(self)
    @cython.locals(fl=double, fr=double, rl=double, rr=double)
    cpdef tuple modal_travels(self, object travels)
    @cython.locals(h_s=double, th_s=double, ph_s=double, h=double, mh_x=double, mh_y=double, c=double,
                   kl=double, ka=double, F_z=double, M_y=double, M_x=double, L=double, rf=double,
                   front=double, rear=double, rx_f=double, rx_r=double, F0=double, r=double, out=list)
    cpdef list _unbounded(self, double v_z, double pitch_rate, double roll_rate, object travels, double a_x,
                          double a_y, object travel_rates=*, object body=*, object road=*)
    @cython.locals(key=tuple, F=list, lo=double, hi=double)
    cpdef list F_ref(self, double v_z, double pitch_rate, double roll_rate, object travels, double a_x=*,
                     double a_y=*, object travel_rates=*, object body=*, object road=*)
    cpdef tuple _state_key(self)
    @cython.locals(key=tuple, F=list, h_s=double, th_s=double, ph_s=double, T=double, area_h=double,
                   h_f=double, lo=double, hi=double, bz=double, by=double, bx=double, v=double)
    cpdef advance(self, double v_z, double pitch_rate, double roll_rate, object travels, double a_x, double a_y,
                  double h, object travel_rates=*, object body=*, object road=*)
