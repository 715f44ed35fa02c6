/* Minimal Eclipse Cyclone DDS (0.10, C) subscriber of the suite's gradient tensors, from
 * the IDL files of idl/ compiled with idlc and only what idl/TOPICS.md says: topic "magtensor/tensor",
 * type magtensor::msg::TensorSample, reader QoS RELIABLE / VOLATILE / KEEP_LAST 100 (profile
 * tensor_10hz; a deadline, if any, no shorter than the writer's).
 *   CYCLONEDDS_URI=file://.../deploy/cyclonedds/loopback.xml cyclone_subscriber DOMAIN COUNT
 * Prints "sequence_number compensated_valid contraction_of_G'" per tensor, exits after COUNT. */
#include <stdio.h>
#include <stdlib.h>

#include "dds/dds.h"
#include "tensor.h"

int main(int argc, char** argv) {
  if (argc != 3) {
    fprintf(stderr, "usage: %s DOMAIN COUNT\n", argv[0]);
    return 2;
  }
  const unsigned long count = strtoul(argv[2], NULL, 10);
  dds_entity_t p = dds_create_participant((dds_domainid_t)atoi(argv[1]), NULL, NULL);
  if (p < 0) return 1;
  dds_entity_t topic = dds_create_topic(p, &magtensor_msg_TensorSample_desc, "magtensor/tensor", NULL, NULL);
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_durability(qos, DDS_DURABILITY_VOLATILE);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 100);
  dds_entity_t reader = dds_create_reader(p, topic, qos, NULL);
  dds_delete_qos(qos);
  if (topic < 0 || reader < 0) return 1;
  unsigned long received = 0;
  int matched = 0;
  for (int idle = 0; received < count && idle < 120 * 100; ++idle) {
    dds_subscription_matched_status_t ms;
    if (!matched && dds_get_subscription_matched_status(reader, &ms) == 0 && ms.current_count > 0) {
      fprintf(stderr, "event=tensor_writer_matched\n");
      matched = 1;
    }
    void* samples[1] = {NULL};
    dds_sample_info_t info[1];
    while (dds_take(reader, samples, info, 1, 1) > 0) {
      const magtensor_msg_TensorSample* t = samples[0];
      if (info[0].valid_data) {
        printf("%llu %d %.17g\n", (unsigned long long)t->sequence_number, t->compensated_valid ? 1 : 0,
               t->raw_invariants.contraction);
        ++received;
        idle = 0;
      }
      dds_return_loan(reader, samples, 1);
    }
    fflush(stdout);
    dds_sleepfor(DDS_MSECS(10));
  }
  dds_delete(p);
  return received >= count ? 0 : 3;
}
