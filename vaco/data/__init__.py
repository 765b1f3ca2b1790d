"""Datasets, read and checked: the in-memory types (`Dataset` for state vectors,
`PixelDataset` for frames held once), the readers of D4RL's hdf5, Minari and V-D4RL's files
and vaco's hdf5 writer, each domain's conventions (`domains`), preprocessing, reference
scores, the sanity checks every recorded tier must pass (`checks`) and compiled minibatch
sampling. Making data (running policies in environments) is `vaco.recording`'s."""

from vaco.data.d4rl import read_hdf5, write_hdf5
from vaco.data.dataset import Dataset, DatasetInfo, check_env_compat
from vaco.data.minari_io import read_minari
from vaco.data.preprocess import Preprocessing, fit_preprocessing
from vaco.data.sampling import Batch, device_arrays, sample_batch
from vaco.data.scores import D4RL_REFERENCE_SCORES, normalized_score, reference_scores
from vaco.data.sources import BUILTIN_DATASETS, load_dataset, projectile_dataset

__all__ = [
    "BUILTIN_DATASETS",
    "D4RL_REFERENCE_SCORES",
    "Batch",
    "Dataset",
    "DatasetInfo",
    "Preprocessing",
    "check_env_compat",
    "device_arrays",
    "fit_preprocessing",
    "load_dataset",
    "normalized_score",
    "projectile_dataset",
    "read_hdf5",
    "read_minari",
    "reference_scores",
    "sample_batch",
    "write_hdf5",
]
