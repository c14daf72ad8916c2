"""The method: genomes, their variation, niching, reproduction, selection and the
objectives, as functions on arrays and genomes (no files, no envs, no processes)."""
