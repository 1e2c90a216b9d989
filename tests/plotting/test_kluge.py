"""Figures of notebook 04: readable labels, the paired T-C1 plot and the station animation."""

import matplotlib.pyplot as plt
import pandas as pd
from PIL import Image

from repro.experiments import kluge as K
from repro.plotting import kluge as KP


def test_tc1_plot_is_paired_and_labelled():
    diffs = pd.DataFrame({"scan_hz": [3.0, 3.0, 1.0], "seed": [1, 2, 1],
                          "num_switches": [-2.0, 1.0, -5.0], "num_fragmentations": [0.0] * 3,
                          "mota": [0.01, -0.01, 0.1]})
    fig = KP.plot_tc1(diffs)
    titles = [ax.get_title() for ax in fig.axes]
    assert titles == ["ID switches", "fragmentations", "MOTA"]
    assert "per seed" in fig.axes[0].get_ylabel()
    assert [t.get_text() for t in fig.axes[0].get_xticklabels()] == ["1 Hz", "3 Hz"]
    assert fig.legends  # which colour means which method
    plt.close(fig)


def test_station_gif_frames_and_size(tmp_path):
    sc = K.run_station(K.SceneConfig(n_people=4, n_cycles=9, record_points=True), seed=0)
    path = tmp_path / "s.gif"
    KP.station_gif(sc, path)
    im = Image.open(path)
    assert im.n_frames == 5  # every second cycle of 9
    assert im.size[0] >= 420
    KP.station_gif(sc, path, frames=range(9))
    assert Image.open(path).n_frames == 9
    fresh = tmp_path / "figures" / "s.gif"  # a figures directory nothing has made yet
    KP.station_gif(sc, fresh, frames=range(2))
    assert Image.open(fresh).n_frames == 2
