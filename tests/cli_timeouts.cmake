# Every discovered test of the hostile-input suite must finish within 20 s in all: a hang fails.
set_tests_properties(HostileInput.EachExitsTwoWithOneLineNamingFileAndProblem
                     HostileInput.DirectoriesMissingAndOversizedFiles PROPERTIES TIMEOUT 20)
