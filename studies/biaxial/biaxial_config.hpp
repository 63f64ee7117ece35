// The biaxial study's configuration, studies/biaxial/biaxial.ini (every key commented there): the grading,
// stone shapes and contact material of the ballast study, the samples and confining stresses, the cell,
// the consolidation and shear controls (biaxial_test.hpp) and the analysis windows (biaxial_analysis.hpp).
#pragma once

#include <string>
#include <vector>

#include "biaxial_analysis.hpp"
#include "biaxial_test.hpp"

namespace dem2d::studies {

// A sample and the confining stresses it is tested at: one case each.
struct SampleCases {
  BiaxialSample sample;
  std::vector<double> confining_stresses_pa;
  double cell_m = 0.0;  // the sample's own cell size (sample.NAME.cell_size), 0: cell.size
};

struct BiaxialStudyConfig {
  BiaxialSettings test;
  ShearAnalysisSettings analysis;
  std::vector<SampleCases> samples;  // those of samples.run, in its order
};

// The test settings of one sample: the study's, with the sample's own cell size if it gives one.
BiaxialSettings sample_settings(const BiaxialStudyConfig& config, const SampleCases& sample);

// The samples the study knows, in the order of its tables: [sample.NAME] sections.
const std::vector<std::string>& biaxial_sample_names();

// Throws std::invalid_argument naming the key, the value and what is allowed.
BiaxialStudyConfig read_biaxial_config(const std::string& ini_text);

}  // namespace dem2d::studies
