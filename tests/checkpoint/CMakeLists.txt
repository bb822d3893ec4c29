# Checkpoint and resume end to end (docs/checkpoint.md): the driftflow CLI
# killed with SIGKILL at random moments and resumed, against a run that was
# never interrupted; and every refusal, with its message.
driftflow_add_test(test_checkpoint
  SOURCES checkpoint_cli.cpp kill_resume.cpp kill_resume_cli_test.cpp network_kill_resume_test.cpp
    refusal_cli_test.cpp serial_kill_resume_test.cpp
  LIBS driftflow::host)
add_dependencies(test_checkpoint driftflow_cli driftflow_test_plugins file_source csv_sink)
# The graphs' other plugins, where this tree builds them (the ThreadSanitizer
# tree leaves the identifier out; its test skips).
foreach(target centering ar_kalman model_identifier allan_sink serial_source
    driftflow_serial_emulator)
  if(TARGET ${target})
    add_dependencies(test_checkpoint ${target})
  endif()
endforeach()
