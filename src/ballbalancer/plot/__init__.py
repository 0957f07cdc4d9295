"""Figures of the results: matplotlib (publication) and a plotly 3D view (private modules)."""

from ._cycles import plot_cycle as plot_cycle
from ._cycles import plot_cycle_branches as plot_cycle_branches
from ._cycles import plot_floquet as plot_floquet
from ._cycles import plot_p_balanced as plot_p_balanced
from ._cycles import plot_pareto as plot_pareto
from ._cycles import plot_poincare as plot_poincare
from ._figures import plot_ball_positions as plot_ball_positions
from ._figures import plot_bifurcation as plot_bifurcation
from ._figures import plot_bifurcation_curves as plot_bifurcation_curves
from ._figures import plot_campbell as plot_campbell
from ._figures import plot_damping_ratios as plot_damping_ratios
from ._figures import plot_mode_shapes as plot_mode_shapes
from ._figures import plot_orbit as plot_orbit
from ._figures import plot_response as plot_response
from ._figures import plot_run_up as plot_run_up
from ._figures import plot_stability_map as plot_stability_map
from ._figures import plot_time_history as plot_time_history
from ._view3d import MAX_EXAGGERATION as MAX_EXAGGERATION
from ._view3d import characteristic_geometry as characteristic_geometry
from ._view3d import plot_characteristic_3d as plot_characteristic_3d
