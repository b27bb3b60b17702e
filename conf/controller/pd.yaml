# PD on the filtered error, tau = Kv r (+ Ki int e) (000, 001)
_target_: nnfbctl.controllers.classical.pd.PD.create
Ki: null                     # integral gain (PID) when given
